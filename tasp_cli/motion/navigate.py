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
    q0, goals = _endpoints(space, start, goal)
    names = space.names
    stats = PlanStats(planner="lattice-astar", seed=seed)
    fine = cfg.step / cfg.validate_factor
    why = _explainer(explain)
    if not is_valid(q0):
        return _in_collision(PlanStatus.INVALID_START, "the start is in collision",
                             why([q0]), names, stats)
    ok_goals = [g for g in goals if is_valid(g)]
    if not ok_goals:
        return _in_collision(PlanStatus.INVALID_GOAL, "every goal pose is in collision",
                             why(goals), names, stats)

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
    ends = [(g, s) for g, s in snapped if s is not None]
    if not ends:
        return _fail(PlanStatus.INVALID_GOAL, names, "no free grid state within "
                     f"{cfg.snap_radius} m of any goal pose", stats)
    found = _search(grid, fk, free, blocked, s0, ends, cfg, stats, candidates, names, t0)
    if isinstance(found, NavResult):
        return found
    states, end = found
    raw = np.array([q0] + [_pose_of(grid, fk, s) for s in states] + [end])
    raw = drop_redundant(space, raw)
    stats.plan_time = time.perf_counter() - t0
    stats.raw_waypoints, stats.raw_length = len(raw), space.path_length(raw)

    path, bad = _simplified(grid, fk, free, space, raw, is_valid, seed, cfg, stats)
    if bad is not None:
        q = space.interpolate(path[bad], path[bad + 1], 0.5)
        return _fail(PlanStatus.BUDGET_EXHAUSTED, names, "the grid path collides near "
                     f"({q[0]:.2f}, {q[1]:.2f}): the grid is too coarse here", stats,
                     why([path[bad], path[bad + 1], q]))
    stats.waypoints, stats.length = len(path), space.path_length(path)
    amax = np.full(space.dim, DEFAULT_ACCELERATION) if acceleration is None else acceleration
    traj = time_parameterize(space, path, velocity, amax=amax, scale=cfg.velocity_scale)
    return NavResult(PlanStatus.SOLVED, names, path, traj, "", (), stats)


def _endpoints(space: JointSpace, start: ArrayLike | None,
               goal: ArrayLike | Sequence[ArrayLike] | None) -> tuple[Array, list[Array]]:
    """The start and the goal poses normalized in ``space``; MotionError when the
    space is not planar or a pose is missing, so that a caller's mistake is told
    before any planning."""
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
    return q0, goals


def _explainer(explain: Explain | None) -> Callable[[list[Array]], tuple[str, ...]]:
    """The names ``explain`` gives for any of some poses, each once in first-seen
    order (the blame of a failure must not depend on a set's order)."""
    def why(qs: list[Array]) -> tuple[str, ...]:
        seen: dict[str, None] = {}
        for q in qs:
            for n in (explain(q) if explain else ()):
                seen.setdefault(n, None)
        return tuple(seen)
    return why


def _in_collision(status: PlanStatus, message: str, blame: tuple[str, ...],
                  names: tuple[str, ...], stats: PlanStats) -> NavResult:
    return _fail(status, names, message + (f" with {', '.join(blame)}" if blame else ""),
                 stats, blame)


def _search(grid: OccupancyGrid, fk: FootprintKernels, free: np.ndarray,
            blocked: np.ndarray, s0: State, ends: list[tuple[Array, State]],
            cfg: NavSettings, stats: PlanStats, candidates: Collection[str] | None,
            names: tuple[str, ...], t0: float) -> NavResult | tuple[list[State], Array]:
    """The lattice states from ``s0`` to one of the snapped goals and that goal's exact
    pose, or the failure.

    Optimistic first: a budgeted A* to every snapped goal usually succeeds at once;
    only when it does not is the connectivity of the lattice computed, which gives the
    definite "no path" and the objects that close it (and costs scipy's import)."""
    def search(targets: list[tuple[Array, State]], budget: int
               ) -> tuple[list[State] | None, int]:
        return astar(free, s0, [s for _, s in targets], resolution=grid.resolution,
                     turn_cost=cfg.turn_cost, max_expansions=budget,
                     weight=cfg.heuristic_weight)

    states, stats.iterations = search(ends, min(cfg.optimistic_expansions,
                                                cfg.max_expansions))
    reachable = ends
    if states is None:
        labels = components(free)
        region = labels == labels[s0]
        reachable = [(g, s) for g, s in ends if region[s]]
        if not reachable:
            stats.plan_time = time.perf_counter() - t0
            return _no_path(grid, fk, blocked, region, s0, [s for _, s in ends],
                            candidates, names, stats)
        states, more = search(reachable, cfg.max_expansions)
        stats.iterations += more
    if states is None:
        stats.plan_time = time.perf_counter() - t0
        return _fail(PlanStatus.BUDGET_EXHAUSTED, names, "A* ran out of its "
                     f"{cfg.max_expansions} expansions", stats)
    return states, next(g for g, s in reachable if s == states[-1])


def on_grid(grid: OccupancyGrid, fk: FootprintKernels, free: np.ndarray) -> Validity:
    """A pose is free on the grid when the footprint is free centred on its cell and on
    the cell's eight neighbours, at the nearest heading and the two next to it: a pose
    lies within a cell and half a heading step of those, so the margin covers what the
    lattice does not sample. About 2 us a check where the world's exact check costs
    30-40, on the same geometry, drawn conservatively, that the lattice path was found
    on."""
    ox, oy = grid.origin
    r, (nx, ny) = grid.resolution, grid.shape
    step = 2 * math.pi / fk.headings
    hn = fk.headings
    turns = free & np.roll(free, 1, axis=0) & np.roll(free, -1, axis=0)
    sure = turns.copy()
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di or dj:
                sure &= _shifted(turns, di, dj)
    ok = sure.reshape(-1).tolist()

    def valid(q: Array) -> bool:
        i, j = math.floor((q[0] - ox) / r), math.floor((q[1] - oy) / r)
        if not (0 <= i < nx and 0 <= j < ny):
            return False
        h = round(q[2] / step) % hn
        return bool(ok[(h * nx + i) * ny + j])

    return valid


def _shifted(free: np.ndarray, di: int, dj: int) -> np.ndarray:
    """free[h, i + di, j + dj] (False beyond the grid's edge), for every heading."""
    out = np.zeros_like(free)
    nx, ny = free.shape[1:]
    out[:, max(0, -di):nx - max(0, di), max(0, -dj):ny - max(0, dj)] = \
        free[:, max(0, di):nx - max(0, -di), max(0, dj):ny - max(0, -dj)]
    return out


def _simplified(grid: OccupancyGrid, fk: FootprintKernels, free: np.ndarray,
                space: JointSpace, raw: Array, is_valid: Validity, seed: int,
                cfg: NavSettings, stats: PlanStats) -> tuple[Array, int | None]:
    """Shortcut the lattice path, then re-validate it densely with the exact check:
    (path, None) or (path, the first bad segment).

    While shortcutting, a pose free on the grid (``on_grid``) is taken as free and only
    the others (near obstacles, and the exact start and goal the grid may not hold) go
    to the exact check; the exact check then has the last word on the result. Only when
    it finds a clipped corner is the path shortcut again with the exact check
    throughout, and failing that the lattice path is kept."""
    fine = cfg.step / cfg.validate_factor
    grid_free = on_grid(grid, fk, free)
    exact = [0]                        # the exact checks shortcutting still made

    def either(q: Array) -> bool:
        if grid_free(q):
            return True
        exact[0] += 1
        return bool(is_valid(q))

    t1 = time.perf_counter()
    rng = np.random.default_rng(derive_seed(seed, "navigate"))
    path, _ = shortcut(space, raw, either, cfg.step, rng,
                       max_attempts=cfg.simplify_attempts, max_checks=cfg.simplify_checks)
    stats.simplify_checks = exact[0]
    stats.simplify_time = time.perf_counter() - t1
    t2 = time.perf_counter()
    bad, stats.validate_checks = first_invalid(space, path, is_valid, fine)
    if bad is not None:                 # the grid let a shortcut clip something
        t3 = time.perf_counter()
        rng = np.random.default_rng(derive_seed(seed, "navigate"))
        path, more = shortcut(space, raw, is_valid, cfg.step, rng,
                              max_attempts=cfg.simplify_attempts,
                              max_checks=cfg.simplify_checks)
        stats.simplify_checks += more
        stats.simplify_time += time.perf_counter() - t3
        bad, n = first_invalid(space, path, is_valid, fine)
        stats.validate_checks += n
    if bad is not None:                 # a shortcut clipped something: keep the grid path
        path = raw
        bad, n = first_invalid(space, path, is_valid, fine)
        stats.validate_checks += n
    stats.validate_time = time.perf_counter() - t2
    return path, bad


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
