"""One motion query, end to end, over plain callables: guard the inputs, check the
start and goals, plan (OMPL), shortcut, re-validate densely, repair, time.

Why callables: the algorithm sees only a JointSpace, a validity function and, to
explain failures, a function naming what a configuration collides with; bind.py is
the one place that makes those from a PyBullet world. So the same pipeline plans an
arm, a whole body, or a toy 2-D problem in a unit test.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.manifest.robot import DEFAULT_ACCELERATION
from tasp_cli.motion import ompl_backend
from tasp_cli.motion.result import MotionError, MotionResult, PlanStats, PlanStatus
from tasp_cli.motion.seeding import derive_seed
from tasp_cli.motion.simplify import first_invalid, segment_valid, shortcut
from tasp_cli.motion.space import Array, JointSpace
from tasp_cli.motion.timing import time_parameterize

Validity = Callable[[Array], bool]
Explain = Callable[[Array], Sequence[str]]


#: How far past a joint limit a start or goal may be and count as at the limit: the
#: rounding of positions in a bundle (1e-6, docs/refinement.md), so that a configuration
#: planned at a limit (IK clips there) and read back from plan.json is still valid.
ROUNDING = 1e-6


@dataclass(frozen=True)
class PlannerSettings:
    """Budgets are counts, never seconds, so results are reproducible.

    ``step`` is the checking resolution while planning and shortcutting (default: a
    thousandth of the space's extent); the final path is re-validated at
    ``step / validate_factor``. Segments that fail are re-planned at the fine step,
    at most ``max_repairs`` times. With ``try_direct`` the straight segment to each
    goal (nearest first) is tried before OMPL, so with a region goal a goal reachable
    in a straight line wins."""

    planner: str = "RRTConnect"
    max_iterations: int = 20000
    step: float | None = None
    validate_factor: int = 10
    #: with ``step`` unset: the planning step as a multiple of the default (a thousandth
    #: of the extent); coarser planning, the same fine re-validation if validate_factor
    #: grows with it
    step_scale: float = 1.0
    simplify_attempts: int = 60
    simplify_checks: int = 6000
    max_repairs: int = 3
    planner_range: float | None = None
    velocity_scale: float = 1.0
    try_direct: bool = True


@dataclass(frozen=True, eq=False)
class MotionProblem:
    """What a planner may know about the world: the space, validity, per-joint
    velocity and acceleration limits, and how to name colliders (no acceleration: the
    manifest language's default)."""

    space: JointSpace
    is_valid: Validity
    velocity: Array
    explain: Explain | None = None
    acceleration: Array | None = None


class _Counter:
    """A validity callable that counts its calls (the per-phase statistics)."""

    def __init__(self, fn: Validity) -> None:
        self.fn, self.n = fn, 0

    def __call__(self, q: Array) -> bool:
        self.n += 1
        return bool(self.fn(q))


def _names(problem: MotionProblem, qs: Sequence[Array]) -> tuple[str, ...]:
    if problem.explain is None:
        return ()
    seen: dict[str, None] = {}
    for q in qs:
        for n in problem.explain(q):
            seen.setdefault(n, None)
    return tuple(seen)


def _fail(problem: MotionProblem, status: PlanStatus, message: str, stats: PlanStats,
          blame: tuple[str, ...] = ()) -> MotionResult:
    return MotionResult(status, problem.space.names, np.empty((0, problem.space.dim)),
                        None, message, blame, stats)


def plan_motion(problem: MotionProblem, start: ArrayLike | None,
                goal: ArrayLike | Sequence[ArrayLike] | None, *, seed: int,
                settings: PlannerSettings | None = None) -> MotionResult:
    """Plan from ``start`` to ``goal``: one configuration, or several (a region goal,
    e.g. IK solutions for one tip pose), any of which may end the path.

    Raises MotionError for malformed queries (no start, no goal, wrong dimension,
    unknown planner); every other outcome is a MotionResult with a status."""
    cfg = settings or PlannerSettings()
    space = problem.space
    q0, goals = _query(space, start, goal, cfg)
    step = cfg.step if cfg.step is not None else \
        ompl_backend.default_step(space) * cfg.step_scale
    fine = step / cfg.validate_factor
    stats = PlanStats(planner=cfg.planner, seed=seed)
    valid_goals = _valid_ends(problem, q0, goals, stats)
    if isinstance(valid_goals, MotionResult):
        return valid_goals
    check = _Counter(problem.is_valid)
    path = _search(problem, q0, valid_goals, check, step, seed, cfg, stats)
    if isinstance(path, MotionResult):
        return path
    t1 = time.perf_counter()
    rng = np.random.default_rng(derive_seed(seed, "simplify"))
    path, _ = shortcut(space, path, check, step, rng, max_attempts=cfg.simplify_attempts,
                       max_checks=cfg.simplify_checks)
    stats.simplify_checks = check.n - stats.plan_checks
    stats.simplify_time = time.perf_counter() - t1

    t2 = time.perf_counter()
    path, ok = _validate_and_repair(problem, check, path, fine, seed, cfg, stats)
    stats.validate_checks = check.n - stats.plan_checks - stats.simplify_checks
    stats.validate_time = time.perf_counter() - t2
    if not ok:
        return _fail(problem, PlanStatus.BUDGET_EXHAUSTED,
                     f"the path still clips obstacles at resolution {fine:.2g} after "
                     f"{stats.repairs} repairs", stats)
    stats.waypoints, stats.length = len(path), space.path_length(path)
    amax = problem.acceleration if problem.acceleration is not None else \
        np.full(space.dim, DEFAULT_ACCELERATION)
    traj = time_parameterize(space, path, problem.velocity, amax=amax,
                             scale=cfg.velocity_scale)
    return MotionResult(PlanStatus.SOLVED, space.names, path, traj, "", (), stats)


def _query(space: JointSpace, start: ArrayLike | None,
           goal: ArrayLike | Sequence[ArrayLike] | None, cfg: PlannerSettings
           ) -> tuple[Array, list[Array]]:
    """The start and the goals, checked, normalized and snapped (MotionError if not)."""
    if start is None:
        raise MotionError("no start configuration given")
    if goal is None:
        raise MotionError("no goal given")
    ompl_backend.check_planner(cfg.planner)
    q0 = space.snap(space.normalize(space.check_dim(start, "the start")), ROUNDING)
    garr = np.asarray(goal, dtype=float)
    if garr.size == 0:
        raise MotionError("the goal region has no configurations")
    goals = [garr] if garr.ndim == 1 else list(garr)
    goals = [space.snap(space.normalize(space.check_dim(g, f"goal {i}")), ROUNDING)
             for i, g in enumerate(goals)]
    if cfg.validate_factor < 1:
        raise MotionError("validate_factor must be >= 1")
    return q0, goals


def _valid_ends(problem: MotionProblem, q0: Array, goals: list[Array], stats: PlanStats
                ) -> list[Array] | MotionResult:
    """The goals within limits and free, or the failure when the start or every goal
    is not (named by what it collides with)."""
    space = problem.space
    bad = space.out_of_bounds(q0)
    if bad:
        return _fail(problem, PlanStatus.INVALID_START,
                     f"the start is outside the limits of {', '.join(bad)}", stats)
    if not problem.is_valid(q0):
        names = _names(problem, [q0])
        return _fail(problem, PlanStatus.INVALID_START, "the start is in collision"
                     + (f" with {', '.join(names)}" if names else ""), stats, names)
    valid_goals = [g for g in goals if not space.out_of_bounds(g) and problem.is_valid(g)]
    if not valid_goals:
        names = _names(problem, [g for g in goals if not space.out_of_bounds(g)])
        why = f"in collision with {', '.join(names)}" if names else \
            "outside the joint limits or in collision"
        return _fail(problem, PlanStatus.INVALID_GOAL,
                     f"all {len(goals)} goal configurations are {why}", stats, names)
    return valid_goals


def _search(problem: MotionProblem, q0: Array, valid_goals: list[Array], check: _Counter,
            step: float, seed: int, cfg: PlannerSettings, stats: PlanStats
            ) -> Array | MotionResult:
    """The raw path: straight to the nearest goal it can reach so, else OMPL's."""
    space = problem.space
    t0 = time.perf_counter()
    path = None
    if cfg.try_direct:                  # head motions in free space are often straight
        for g in sorted(valid_goals, key=lambda g: space.distance(q0, g)):
            if segment_valid(space, q0, g, check, step):
                path = np.array([q0, g])
                break
    if path is None:
        raw = ompl_backend.solve(space, q0, valid_goals, check,
                                 planner=cfg.planner, max_iterations=cfg.max_iterations,
                                 step=step, seed=derive_seed(seed, "plan"),
                                 planner_range=cfg.planner_range)
        stats.iterations = raw.iterations
        if not raw.exact:
            stats.plan_checks = check.n
            stats.plan_time = time.perf_counter() - t0
            return _fail(problem, PlanStatus.BUDGET_EXHAUSTED,
                         f"{cfg.planner} found no path in {cfg.max_iterations} iterations "
                         f"({raw.status})", stats)
        path = raw.path
    stats.plan_time = time.perf_counter() - t0
    stats.plan_checks = check.n
    stats.raw_waypoints, stats.raw_length = len(path), space.path_length(path)
    return path


def _validate_and_repair(problem: MotionProblem, check: Validity, path: Array,
                         fine: float, seed: int, cfg: PlannerSettings, stats: PlanStats,
                         ) -> tuple[Array, bool]:
    """Check the path at the fine step; re-plan a failing segment between its own
    (valid) endpoints at the fine step, and check again from there."""
    space = problem.space
    begin = 0
    while True:
        bad, _ = first_invalid(space, path, check, fine, begin=begin)
        if bad is None:
            return path, True
        if stats.repairs >= cfg.max_repairs:
            return path, False
        stats.repairs += 1
        a, b = path[bad], path[bad + 1]
        if not (check(a) and check(b)):
            return path, False
        raw = ompl_backend.solve(space, a, [b], check, planner=cfg.planner,
                                 max_iterations=cfg.max_iterations, step=fine,
                                 seed=derive_seed(seed, "repair", stats.repairs),
                                 planner_range=cfg.planner_range)
        if not raw.exact:
            return path, False
        path = np.vstack([path[:bad], raw.path, path[bad + 2 :]])
        begin = bad
