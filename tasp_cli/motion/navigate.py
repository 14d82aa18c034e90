"""Navigation of a planar base: SE2 lattice A* over the footprint on an occupancy grid,
then shortcutting and dense re-validation against the robot's own collision check.

Why this order: the grid answers "is there a way at all?" fast and definitely, and
when there is none it can say which objects closed it (the closed door); the
lattice path it returns is conservative, so the exact check (a callable, usually the
PyBullet checker) both shortens it and has the last word.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.manifest.robot import DEFAULT_ACCELERATION
from tasp_cli.motion.grid import FootprintKernels, OccupancyGrid
from tasp_cli.motion.lattice import State, astar, boundary, components, cspace_obstacles
from tasp_cli.motion.result import MotionError, NavResult, PlanStats, PlanStatus
from tasp_cli.motion.seeding import derive_seed
from tasp_cli.motion.simplify import drop_redundant, first_invalid, segment_valid, shortcut
from tasp_cli.motion.space import Array, JointSpace
from tasp_cli.motion.timing import time_parameterize

Validity = Callable[[Array], bool]
Explain = Callable[[Array], Sequence[str]]


@dataclass(frozen=True)
class NavSettings:
    """``turn_cost`` is what one heading step costs in metres; ``step`` is the exact
    check's resolution while shortcutting, re-validated at ``step / validate_factor``."""

    turn_cost: float = 0.15
    #: weighted A*: the lattice path costs at most this factor more than the cheapest,
    #: and shortcutting straightens it afterwards; 1.5 expands a fraction of the states
    heuristic_weight: float = 1.5
    #: expansions of the first, optimistic search before connectivity is computed
    optimistic_expansions: int = 12_000
    snap_radius: float = 0.2
    max_expansions: int = 400_000
    step: float = 0.02
    validate_factor: int = 4
    simplify_attempts: int = 60
    simplify_checks: int = 4000
    velocity_scale: float = 1.0


def _fail(status: PlanStatus, names: tuple[str, ...], message: str, stats: PlanStats,
          blame: tuple[str, ...] = (), **extra: object) -> NavResult:
    return NavResult(status, names, np.empty((0, 3)), None, message, blame, stats,
                     **extra)  # type: ignore[arg-type]


def _snap(grid: OccupancyGrid, fk: FootprintKernels, free: np.ndarray, pose: Array,
          space: JointSpace, is_valid: Validity, radius: float, step: float,
          to_pose: bool) -> State | None:
    """The nearest free lattice state joined to the exact pose by a valid segment."""
    ci, cj = grid.cell_of(pose[0], pose[1])
    h0 = fk.heading_of(pose[2])
    r = max(1, math.ceil(radius / grid.resolution))
    cands = []
    for dh in (0, -1, 1):
        h = (h0 + dh) % fk.headings
        for i in range(ci - r, ci + r + 1):
            for j in range(cj - r, cj + r + 1):
                if not grid.inside(i, j) or not free[h, i, j]:
                    continue
                x, y = grid.center(i, j)
                d = math.hypot(float(x) - pose[0], float(y) - pose[1])
                if d <= radius + 1e-9:
                    cands.append((d + abs(dh) * 0.05, h, i, j))
    for _, h, i, j in sorted(cands):
        q = _pose_of(grid, fk, (h, i, j))
        a, b = (q, pose) if to_pose else (pose, q)
        if is_valid(q) and segment_valid(space, a, b, is_valid, step):
            return (h, i, j)
    return None


def _pose_of(grid: OccupancyGrid, fk: FootprintKernels, s: State) -> Array:
    x, y = grid.center(s[1], s[2])
    return np.array([float(x), float(y), float(np.angle(np.exp(1j * fk.yaw(s[0]))))])


def navigate(grid: OccupancyGrid, fk: FootprintKernels, space: JointSpace,
             start: ArrayLike | None, goal: ArrayLike | Sequence[ArrayLike] | None, *,
             is_valid: Validity, velocity: ArrayLike, seed: int,
             acceleration: ArrayLike | None = None,
             explain: Explain | None = None, candidates: Collection[str] | None = None,
             settings: NavSettings | None = None) -> NavResult:
    """Plan the base from ``start`` to ``goal`` (one pose or several) in ``space``
    (an "se2" JointSpace of the base joints). ``candidates`` limits blame to objects
    some skill can change; None allows all."""
    cfg = settings or NavSettings()
    if space.kind != "se2":
        raise MotionError("navigation plans in an 'se2' space (x, y, yaw)")
    if start is None or goal is None:
        raise MotionError("navigation needs a start pose and a goal pose")
    q0 = space.normalize(space.check_dim(start, "the start"))
    garr = np.asarray(goal, dtype=float)
    goals = [space.normalize(space.check_dim(g, f"goal {k}"))
             for k, g in enumerate([garr] if garr.ndim == 1 else garr)]
    if not goals:
        raise MotionError("no goal pose given")
    names = space.names
    stats = PlanStats(planner="lattice-astar", seed=seed)
    fine = cfg.step / cfg.validate_factor

    def why(qs: list[Array]) -> tuple[str, ...]:
        seen: dict[str, None] = {}
        for q in qs:
            for n in (explain(q) if explain else ()):
                seen.setdefault(n, None)
        return tuple(seen)

    if not is_valid(q0):
        b = why([q0])
        return _fail(PlanStatus.INVALID_START, names, "the start is in collision"
                     + (f" with {', '.join(b)}" if b else ""), stats, b)
    ok_goals = [g for g in goals if is_valid(g)]
    if not ok_goals:
        b = why(goals)
        return _fail(PlanStatus.INVALID_GOAL, names, "every goal pose is in collision"
                     + (f" with {', '.join(b)}" if b else ""), stats, b)

    t0 = time.perf_counter()
    blocked = cspace_obstacles(grid.occupied, fk)
    free = ~blocked
    s0 = _snap(grid, fk, free, q0, space, is_valid, cfg.snap_radius, fine, to_pose=False)
    if s0 is None:
        return _fail(PlanStatus.INVALID_START, names, "no free grid state within "
                     f"{cfg.snap_radius} m of the start (clearance below the grid's "
                     "resolution?)", stats, why([q0]))
    snapped = [(g, _snap(grid, fk, free, g, space, is_valid, cfg.snap_radius, fine,
                         to_pose=True)) for g in ok_goals]
    snapped = [(g, s) for g, s in snapped if s is not None]
    if not snapped:
        return _fail(PlanStatus.INVALID_GOAL, names, "no free grid state within "
                     f"{cfg.snap_radius} m of any goal pose", stats)
    # Optimistic first: a budgeted A* to every snapped goal usually succeeds at once;
    # only when it does not is the connectivity of the lattice computed, which gives
    # the definite "no path" and the objects that close it (and costs scipy's import).
    states, stats.iterations = astar(free, s0, [s for _, s in snapped],
                                     resolution=grid.resolution, turn_cost=cfg.turn_cost,
                                     max_expansions=min(cfg.optimistic_expansions,
                                                        cfg.max_expansions),
                                     weight=cfg.heuristic_weight)
    reachable = snapped
    if states is None:
        labels = components(free)
        region = labels == labels[s0]
        reachable = [(g, s) for g, s in snapped if region[s]]
        if not reachable:
            stats.plan_time = time.perf_counter() - t0
            return _no_path(grid, fk, blocked, region, s0, [s for _, s in snapped],
                            candidates, names, stats)
        states, more = astar(free, s0, [s for _, s in reachable],
                             resolution=grid.resolution, turn_cost=cfg.turn_cost,
                             max_expansions=cfg.max_expansions,
                             weight=cfg.heuristic_weight)
        stats.iterations += more
    if states is None:
        stats.plan_time = time.perf_counter() - t0
        return _fail(PlanStatus.BUDGET_EXHAUSTED, names, "A* ran out of its "
                     f"{cfg.max_expansions} expansions", stats)
    end = next(g for g, s in reachable if s == states[-1])
    raw = np.array([q0] + [_pose_of(grid, fk, s) for s in states] + [end])
    raw = drop_redundant(space, raw)
    stats.plan_time = time.perf_counter() - t0
    stats.raw_waypoints, stats.raw_length = len(raw), space.path_length(raw)

    t1 = time.perf_counter()
    rng = np.random.default_rng(derive_seed(seed, "navigate"))
    path, stats.simplify_checks = shortcut(space, raw, is_valid, cfg.step, rng,
                                           max_attempts=cfg.simplify_attempts,
                                           max_checks=cfg.simplify_checks)
    stats.simplify_time = time.perf_counter() - t1
    t2 = time.perf_counter()
    bad, n = first_invalid(space, path, is_valid, fine)
    stats.validate_checks = n
    if bad is not None:                 # a shortcut clipped something: keep the grid path
        path = raw
        bad, n = first_invalid(space, path, is_valid, fine)
        stats.validate_checks += n
    stats.validate_time = time.perf_counter() - t2
    if bad is not None:
        q = space.interpolate(path[bad], path[bad + 1], 0.5)
        return _fail(PlanStatus.BUDGET_EXHAUSTED, names, "the grid path collides near "
                     f"({q[0]:.2f}, {q[1]:.2f}): the grid is too coarse here", stats,
                     why([path[bad], path[bad + 1], q]))
    stats.waypoints, stats.length = len(path), space.path_length(path)
    amax = np.full(space.dim, DEFAULT_ACCELERATION) if acceleration is None else acceleration
    traj = time_parameterize(space, path, velocity, amax=amax, scale=cfg.velocity_scale)
    return NavResult(PlanStatus.SOLVED, names, path, traj, "", (), stats)


def _no_path(grid: OccupancyGrid, fk: FootprintKernels, blocked: np.ndarray,
             region: np.ndarray, s0: State, goals: list[State],
             candidates: Collection[str] | None, names: tuple[str, ...],
             stats: PlanStats) -> NavResult:
    """Which objects bound the start's region, and which of the changeable ones would
    alone reconnect start and goal if they were gone."""
    rim = boundary(region) & blocked
    per_object = {n: cspace_obstacles(m, fk, outside_occupied=False)
                  for n, m in grid.layers.items() if m.any()}
    bounding = tuple(n for n, c in per_object.items() if (c & rim).any())
    blame = []
    for n in bounding:
        if candidates is not None and n not in candidates:
            continue
        rest = np.zeros(grid.shape, dtype=bool)
        for other, m in grid.layers.items():
            if other != n:
                rest |= m
        lab = components(~cspace_obstacles(rest, fk))
        if lab[s0] and any(lab[g] == lab[s0] for g in goals):
            blame.append(n)
    shown = blame or list(bounding)
    touch = np.zeros(grid.shape, dtype=bool)
    for n in shown:
        touch |= (per_object[n] & rim).any(axis=0)
    ii, jj = np.nonzero(touch)
    cx, cy = grid.center(ii, jj)
    cells = np.stack([cx, cy], axis=1) if len(ii) else np.empty((0, 2))
    msg = ("no path: the region reachable from the start is closed by "
           + (", ".join(blame) if blame else "fixed geometry ("
              + ", ".join(bounding) + ")"))
    return _fail(PlanStatus.NO_PATH, names, msg, stats, tuple(blame),
                 bounding=bounding, cells=cells)
