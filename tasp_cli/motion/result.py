"""What the motion layer returns: a status, the path, its timing, and what went wrong.

Why: refinement must tell "no path exists" (navigation's definite answer, which it
turns into an obstruction fact naming the blamed objects) from "the start collides"
and from "the sample budget ran out" (evidence, not proof). So results always carry a
status and whatever the query learned; they are never None.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray


class PlanStatus(StrEnum):
    SOLVED = "solved"
    NO_PATH = "no_path"                  # definite: no path exists at this resolution
    INVALID_START = "invalid_start"
    INVALID_GOAL = "invalid_goal"
    BUDGET_EXHAUSTED = "budget_exhausted"  # the count budget ran out; a path may exist


class MotionError(ValueError):
    """A malformed query (missing start or goal, wrong dimension, unknown planner):
    a bug in the caller, raised before OMPL sees it (OMPL would crash)."""


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A time-parameterized path, shaped like ROS ``trajectory_msgs/JointTrajectory``."""

    joint_names: tuple[str, ...]
    positions: NDArray[np.float64]        # (N, dof)
    time_from_start: NDArray[np.float64]  # (N,), starts at 0, strictly increasing
    velocities: NDArray[np.float64] | None = None     # (N, dof)
    accelerations: NDArray[np.float64] | None = None  # (N, dof)

    @property
    def duration(self) -> float:
        return float(self.time_from_start[-1]) if len(self.time_from_start) else 0.0

    def to_json(self) -> dict[str, Any]:
        return {"joint_names": list(self.joint_names),
                "positions": self.positions.tolist(),
                "time_from_start": self.time_from_start.tolist()}


@dataclass
class PlanStats:
    """Counts and times of one query; counts are deterministic, times are not."""

    planner: str = ""
    seed: int = 0
    iterations: int = 0          # planner loop iterations (termination-condition calls)
    plan_checks: int = 0         # validity checks while planning
    simplify_checks: int = 0
    validate_checks: int = 0
    repairs: int = 0             # segments re-planned after failing dense validation
    raw_waypoints: int = 0
    waypoints: int = 0
    raw_length: float = 0.0
    length: float = 0.0
    plan_time: float = 0.0
    simplify_time: float = 0.0
    validate_time: float = 0.0

    def to_json(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass(eq=False)
class MotionResult:
    """One motion query's outcome. ``path`` is (N, dof), empty unless solved;
    ``blame`` names the objects in collision at an invalid start or goal."""

    status: PlanStatus
    joint_names: tuple[str, ...]
    path: NDArray[np.float64]
    trajectory: Trajectory | None = None
    message: str = ""
    blame: tuple[str, ...] = ()
    stats: PlanStats = field(default_factory=PlanStats)

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED

    def to_json(self) -> dict[str, Any]:
        return {"status": str(self.status), "message": self.message,
                "blame": list(self.blame),
                "trajectory": self.trajectory.to_json() if self.trajectory else None,
                "stats": self.stats.to_json()}


@dataclass(eq=False)
class NavResult(MotionResult):
    """A navigation outcome. On ``no_path``, ``blame`` names the changeable objects
    (doors, movable things) whose removal alone would open a way, ``bounding`` every
    object whose cells bound the region reachable from the start (walls included),
    and ``cells`` the world x, y of the lattice cells where that region meets the
    blamed objects (the bounding ones if none is blamed)."""

    bounding: tuple[str, ...] = ()
    cells: NDArray[np.float64] = field(default_factory=lambda: np.empty((0, 2)))

    def to_json(self) -> dict[str, Any]:
        out = super().to_json()
        out.update(bounding=list(self.bounding), cells=self.cells.round(4).tolist())
        return out
