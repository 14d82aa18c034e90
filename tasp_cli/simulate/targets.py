"""The plain data execution-time adjustment passes around: motions, re-resolved
targets and the motions planned for one phase of a step.

Apart from adjust.py so the runner, the executor and the recovery code share them
without the planner that makes them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tasp_cli.bundle.format import Segment
from tasp_cli.world.transforms import PoseT, angle_between


@dataclass
class Path:
    """One executable motion: joint names and an (N, dof) array of waypoints."""

    kind: str
    joints: list[str]
    points: np.ndarray

    @classmethod
    def of(cls, seg: Segment) -> Path:
        return cls(seg.kind, list(seg.joint_names),
                   np.array([pt.positions for pt in seg.points], dtype=float))


@dataclass
class Goal:
    """A re-resolved tip (or tool-frame) target."""

    group: str
    tool: tuple[str, str] | None
    pose: PoseT
    tol_xyz: float
    tol_rpy: float
    #: rotation taking a direction in the tip frame into this target's frame, when the
    #: target is a held object's (a placement) and the manifest's approach is the tip's
    approach_in: np.ndarray | None = None

    def error(self, pose: PoseT) -> tuple[float, float]:
        return (float(np.linalg.norm(pose[0] - self.pose[0])),
                angle_between(pose[1], self.pose[1]))

    def holds(self, pose: PoseT, slack: float = 1.0) -> bool:
        ep, er = self.error(pose)
        return ep <= self.tol_xyz * slack and (self.tol_rpy >= np.pi or er <= self.tol_rpy * slack)


@dataclass
class Plan:
    """Adjusted motions for one phase, or why there are none."""

    paths: list[Path]
    replanned: bool = False
    failure: str = ""

    @property
    def ok(self) -> bool:
        return not self.failure
