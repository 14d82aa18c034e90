"""OMPL behind a plain-callable interface: a JointSpace, a start, goal states, a
validity callable and a count budget in; a path of numpy states out.

Why here and nowhere else: OMPL 2.x's nanobind API has sharp edges (solve() without
a start or goal segfaults; writing past a state's dimension corrupts the heap; a
wall-clock budget makes results depend on machine load). This module is the only
one that touches OMPL objects: it checks every input first, bounds the search by
the number of planner iterations (a termination condition that counts its own
calls, which RRTConnect evaluates once per iteration), builds all OMPL objects of a
query after re-seeding (see seeding.py) and lets none of them outlive the call.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tasp_cli.motion.result import MotionError
from tasp_cli.motion.seeding import ompl, reseed
from tasp_cli.motion.space import Array, JointSpace

#: Planners selectable by name (ompl.geometric classes), each measured here to give
#: identical paths for identical seeds. RRTConnect is the default: bidirectional and
#: fast on the narrow passages of manipulation. The asymptotically optimal ones
#: (RRTstar, BITstar, AORRTC...) use their whole iteration budget. PRM and PRMstar
#: are left out: they grow the roadmap in a second thread, which deadlocks on a
#: Python termination condition.
PLANNERS: tuple[str, ...] = (
    "RRTConnect", "RRT", "RRTstar", "InformedRRTstar", "BITstar", "AORRTC",
    "FMT", "BFMT", "KPIECE1", "BKPIECE1", "LBKPIECE1",
)

Validity = Callable[[Array], bool]


@dataclass(eq=False)
class RawSolution:
    """``exact`` is True when the planner connected start and goal; ``path`` is then
    (N, dof) with the start first and one of the goals last."""

    exact: bool
    path: Array
    status: str
    iterations: int
    checks: int


def check_planner(name: str) -> str:
    if name not in PLANNERS:
        from tasp_cli.errors import did_you_mean

        raise MotionError(f"unknown planner '{name}'{did_you_mean(name, PLANNERS)}; "
                          f"choose one of: {', '.join(PLANNERS)}")
    return name


def _bounds(ob: Any, lo: Array, hi: Array) -> Any:
    b = ob.RealVectorBounds(len(lo))
    for i, (a, z) in enumerate(zip(lo, hi, strict=True)):
        b.setLow(i, float(a))
        b.setHigh(i, float(z) if z > a else float(a) + 1e-9)   # OMPL needs low < high
    return b


class _Space:
    """An OMPL state space built from a JointSpace, with numpy <-> State converters."""

    def __init__(self, ob: Any, space: JointSpace) -> None:
        self.kind = space.kind
        self.dim = space.dim
        if space.kind == "vector":
            self.space = ob.RealVectorStateSpace(space.dim)
            self.space.setBounds(_bounds(ob, space.lower, space.upper))
            return
        se2 = ob.SE2StateSpace()
        se2.setBounds(_bounds(ob, space.lower[:2], space.upper[:2]))
        if space.kind == "se2":
            self.space = se2
            return
        arm = ob.RealVectorStateSpace(space.dim - 3)
        arm.setBounds(_bounds(ob, space.lower[3:], space.upper[3:]))
        self.space = ob.CompoundStateSpace()
        self.space.addSubspace(se2, 1.0)
        self.space.addSubspace(arm, 1.0)

    def to_numpy(self, s: Any) -> Array:
        if self.kind == "vector":
            return np.array(s[0 : self.dim], dtype=float)
        base = s if self.kind == "se2" else s[0]
        head = [base.getX(), base.getY(), base.getYaw()]
        if self.kind == "se2":
            return np.array(head, dtype=float)
        return np.array(head + list(s[1][0 : self.dim - 3]), dtype=float)

    def write(self, s: Any, q: Array) -> None:
        if q.shape != (self.dim,):          # never write past the state's dimension
            raise MotionError(f"state of {q.size} values for a {self.dim}-D space")
        if self.kind == "vector":
            s[0 : self.dim] = [float(v) for v in q]
            return
        base = s if self.kind == "se2" else s[0]
        base.setX(float(q[0]))
        base.setY(float(q[1]))
        base.setYaw(float(q[2]))
        if self.kind == "se2+vector":
            s[1][0 : self.dim - 3] = [float(v) for v in q[3:]]


def solve(space: JointSpace, start: Array, goals: Sequence[Array], is_valid: Validity, *,
          planner: str = "RRTConnect", max_iterations: int = 20000, step: float,
          seed: int, planner_range: float | None = None) -> RawSolution:
    """Plan from ``start`` to any of ``goals`` (a GoalStates goal: several IK solutions
    make a region goal). ``step`` is the collision-checking resolution along edges in
    the space's units; ``seed`` (1 <= seed < 2**31) fixes every random draw.

    The caller has checked that start and goals are valid; they are re-checked here
    only for dimension (OMPL would corrupt memory), not for collisions."""
    start, goals = _checked_query(space, start, goals, planner, max_iterations, step)
    reseed(seed)                       # before this query's first OMPL object
    ob, og, _ = ompl()
    wrapped = _Space(ob, space)
    si = ob.SpaceInformation(wrapped.space)
    checks = [0]
    to_numpy = wrapped.to_numpy

    def validity(s: Any) -> bool:
        checks[0] += 1
        return bool(is_valid(to_numpy(s)))

    si.setStateValidityChecker(validity)
    si.setStateValidityCheckingResolution(min(1.0, step / si.getMaximumExtent()))
    si.setup()
    pdef = _problem(ob, si, wrapped, start, goals)
    algo = _planner(og, planner, si, pdef, planner_range)
    calls = [0]

    def out_of_budget() -> bool:
        calls[0] += 1
        return calls[0] > max_iterations

    status = algo.solve(ob.PlannerTerminationCondition(out_of_budget))
    code = status.getStatus()
    exact = code == ob.PlannerStatus.EXACT_SOLUTION
    path = np.empty((0, space.dim))
    if exact:
        states = pdef.getSolutionPath().getStates()
        path = np.array([to_numpy(st) for st in states], dtype=float)
        path = space.normalize(path)
    return RawSolution(exact=exact, path=path, status=str(code.name).lower(),
                       iterations=min(calls[0], max_iterations), checks=checks[0])


def _checked_query(space: JointSpace, start: Array, goals: Sequence[Array], planner: str,
                   max_iterations: int, step: float) -> tuple[Array, list[Array]]:
    """The start and goals checked for dimension, and the settings for range: OMPL
    would corrupt memory or spin on what it is not told is wrong."""
    check_planner(planner)
    if max_iterations < 1:
        raise MotionError(f"max_iterations must be >= 1, got {max_iterations}")
    if not step > 0:
        raise MotionError(f"the checking step must be positive, got {step}")
    start = space.check_dim(start, "the start")
    if not goals:
        raise MotionError("no goal state: OMPL cannot solve without a goal")
    return start, [space.check_dim(g, f"goal {i}") for i, g in enumerate(goals)]


def _problem(ob: Any, si: Any, wrapped: _Space, start: Array, goals: list[Array]) -> Any:
    """The OMPL problem definition: the start state and a GoalStates goal of all goals."""
    pdef = ob.ProblemDefinition(si)
    s = si.allocState()
    wrapped.write(s, start)
    pdef.addStartState(s)
    goal = ob.GoalStates(si)
    for g in goals:
        gs = si.allocState()
        wrapped.write(gs, g)
        goal.addState(gs)
    pdef.setGoal(goal)
    return pdef


def _planner(og: Any, planner: str, si: Any, pdef: Any, planner_range: float | None) -> Any:
    """The named OMPL planner set up on ``pdef``; MotionError when it cannot plan in
    this space."""
    algo = getattr(og, planner)(si)
    if planner_range is not None and hasattr(algo, "setRange"):
        algo.setRange(float(planner_range))
    algo.setProblemDefinition(pdef)
    try:
        algo.setup()
    except RuntimeError as exc:       # e.g. KPIECE without a projection for this space
        raise MotionError(f"planner {planner} cannot be used on this space: {exc}") from exc
    return algo


def default_step(space: JointSpace, fraction: float = 0.001) -> float:
    """The planning resolution measured to give clean 7-DoF paths: a
    thousandth of the space's extent (about 0.014 rad for the iiwa arm)."""
    return max(1e-6, fraction * space.extent) if math.isfinite(space.extent) else 1e-3
