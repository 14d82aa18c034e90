"""The ``force_control`` skill class: Erase, pressing a held tool on a surface.

:func:`wipe` presses the held tool's frame (the eraser's felt, ``tool`` of the step)
onto the surface named ``board`` at a target ``normal_force`` (N) and sweeps it over
the surface in rows, boustrophedon, while a PI loop on the measured normal force
(summed from the contact points between tool and surface) adjusts how deep the tool
is commanded into the surface. Cells are marked covered only while the force is in
``force_band``; the skill succeeds when the covered fraction reaches ``coverage``,
then moves the tool to where its termination envelope says it ends.

Params (the manifest's ``implementation.params``): ``normal_force`` (15),
``force_band`` ([8, 25]), ``rows`` (at least this many rows; more if the tool's
footprint needs them), ``coverage`` (0.9), ``speed`` (m/s, 0.3), ``rate`` (Hz, 30).

Conventions: the surface object's frame has its origin on the writing surface with
+x out of it (the board of the Spot manifest); the tool frame's +x points out of
the tool surface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tasp_cli.skills.protocol import SkillContext, SkillOutcome
from tasp_cli.world.transforms import as_pose, compose, invert, quat_to_matrix

#: Commanded depth limits, m (negative: off the surface).
DEPTH = (-0.01, 0.03)
#: PI gains of the force loop, m per N per control step (for a contact stiffness of a
#: few kN/m, as a felt pad has).
KP, KI = 1.0e-4, 1.0e-4
#: Largest joint step between consecutive control points, rad (more: a branch change).
JUMP = 0.25
#: How far the tool backs off the surface to change arm configuration, m.
CLEARANCE = 0.15


@dataclass
class _Loop:
    """The force loop's state: where the arm is, how deep the tool is commanded."""

    q: np.ndarray
    depth: float = DEPTH[0]
    integral: float = 0.0
    steps: int = 0
    in_band: int = 0
    force_sum: float = 0.0


def wipe(ctx: SkillContext) -> SkillOutcome:
    p = ctx.params
    target = float(p.get("normal_force", 15.0))
    band = tuple(float(v) for v in p.get("force_band", (0.5 * target, 1.5 * target)))
    goal = float(p.get("coverage", 0.9))
    speed, rate = float(p.get("speed", 0.3)), float(p.get("rate", 30.0))
    if ctx.tool is None or ctx.group is None:
        return SkillOutcome.failure("force control needs a held tool frame and an arm")
    board = ctx.args.get("board") or next(iter(ctx.args.values()))
    tool, group = ctx.tool, ctx.group
    joints = ctx.joints(group)
    surface = ctx.object_pose(board)
    start = ctx.tool_pose(group, tool)
    lo, hi = ctx.extent(board)
    foot = _footprint(ctx, tool, surface, start)
    rows, horizontal = _rows(hi - lo, foot, int(p.get("rows", 1)))
    pattern = _pattern(lo, hi, foot, rows, horizontal)
    end = ctx.termination if ctx.termination is not None else start
    end_plane = compose(invert(surface), end)[0]
    start_plane = compose(invert(surface), start)[0]

    def pose_at(y: float, z: float, depth: float) -> Any:
        return compose(surface, as_pose((float(hi[0]) - depth, y, z)))[0], start[1]

    # one IK branch for the whole sweep, found before touching the board; rows are cut
    # back where that arm cannot reach (the coverage check then says if that was enough)
    found = _plan_sweep(ctx, group, tool, pattern, finish_at=(float(end_plane[1]),
                                                             float(end_plane[2])),
                        pose_at=pose_at, step=speed / rate)
    if found is None:
        return SkillOutcome.failure(f"no arm configuration reaches {board} with the tool "
                                    "square to it")
    pattern, sweep, seeds = found
    loop = _Loop(ctx.positions(joints))
    here = (float(start_plane[1]), float(start_plane[2]))
    lead = _densify([here, pattern[0]], speed / rate)
    track = _track(ctx, group, tool, [pose_at(y, z, DEPTH[0]) for y, z in lead], loop.q)
    if len(track) < len(lead) or float(np.max(np.abs(track[-1] - seeds[0]))) > JUMP:
        why = _reconfigure(ctx, group, tool, joints, loop, here, pattern[0], seeds[0], pose_at)
        if why:
            return SkillOutcome.failure(why)
        here = pattern[0]
    dt = 1.0 / rate

    def go(y: float, z: float, seed: np.ndarray) -> str:
        sol = _solve(ctx, group, tool, pose_at(y, z, loop.depth), loop.q, seed)
        if sol is None:
            return f"the arm cannot reach the board at ({y:.2f}, {z:.2f})"
        m = ctx.drive(joints, sol, dt)
        loop.q = sol
        return "" if m.ok else f"wiping {m.message}"

    def regulate() -> float:
        force = ctx.normal_force(tool[0], board)
        err = target - force
        loop.integral = float(np.clip(loop.integral + err * dt, -20.0, 20.0))
        loop.depth = float(np.clip(loop.depth + KP * err + KI * loop.integral, *DEPTH))
        return force

    covered = ctx.coverage(board)
    for y, z in _densify([here, pattern[0]], speed / rate):
        if why := go(y, z, loop.q):
            return SkillOutcome.failure(why, coverage=round(covered, 3))
    for _ in range(int(2 * rate)):  # press until the force is in its band
        if band[0] <= regulate() <= band[1]:
            break
        if why := go(*pattern[0], seeds[0]):
            return SkillOutcome.failure(why, coverage=round(covered, 3))
    last = 0
    for k, (y, z) in enumerate(sweep):
        last = k
        regulate()
        if why := go(y, z, seeds[k]):
            return SkillOutcome.failure(why, coverage=round(covered, 3))
        force = ctx.normal_force(tool[0], board)
        loop.steps += 1
        loop.force_sum += force
        if band[0] <= force <= band[1]:
            loop.in_band += 1
            covered = ctx.mark_coverage(tool[0], board)
        if covered >= goal and (y, z) in pattern:
            break
    loop.depth = 0.0
    tail = _densify([sweep[last], (float(end_plane[1]), float(end_plane[2]))], speed / rate)
    for y, z in tail:
        if why := go(y, z, loop.q):
            return SkillOutcome.failure(why, coverage=round(covered, 3))
    n = max(1, loop.steps)
    data = {"coverage": round(covered, 3), "rows": rows,
            "mean_force": round(loop.force_sum / n, 2), "in_band": round(loop.in_band / n, 3)}
    if covered < goal:
        return SkillOutcome.failure(f"covered {covered:.0%} of {board}, below {goal:.0%}",
                                    **data)
    return SkillOutcome.success(f"covered {covered:.0%} of {board} at a mean "
                                f"{data['mean_force']} N", **data)


def _solve(ctx: SkillContext, group: str, tool: tuple[str, str], pose: Any, q: np.ndarray,
           seed: np.ndarray) -> np.ndarray | None:
    """IK near ``seed`` that does not jump away from ``q``."""
    for s in (seed, q):
        sol = ctx.ik(group, pose, tool=tool, seed=s, tol_xyz=0.002, free_roll=True)
        if sol is not None and float(np.max(np.abs(sol - q))) <= JUMP:
            return sol
    return None


def _track(ctx: SkillContext, group: str, tool: tuple[str, str], poses: list[Any],
           q: np.ndarray) -> list[np.ndarray]:
    """Joint values along the poses from ``q``, continuous, as far as they go."""
    out: list[np.ndarray] = []
    for pose in poses:
        sol = ctx.ik(group, pose, tool=tool, seed=q, tol_xyz=0.002, free_roll=True)
        if sol is None or float(np.max(np.abs(sol - q))) > JUMP:
            break
        out.append(sol)
        q = sol
    return out


def _plan_sweep(ctx: SkillContext, group: str, tool: tuple[str, str],
                pattern: list[tuple[float, float]], *, finish_at: tuple[float, float],
                pose_at: Any, step: float, tries: int = 10
                ) -> tuple[list[tuple[float, float]], list[tuple[float, float]],
                           list[np.ndarray]] | None:
    """(pattern, densified sweep, joint seeds along it) on the IK branch that sweeps the
    most of the surface: the current branch first, then others from perturbed seeds.
    Each row is cut back from its ends to what that branch reaches continuously."""
    q0 = ctx.positions(ctx.joints(group))
    rows = [(pattern[i], pattern[i + 1]) for i in range(0, len(pattern), 2)]
    full = sum(math.dist(a, b) for a, b in rows)
    best: tuple[float, Any] | None = None
    for attempt in range(tries):
        q: np.ndarray | None = q0 if attempt == 0 else q0 + ctx.rng.normal(0.0, 1.2, len(q0))
        cut: list[tuple[float, float]] = []
        for a, b in rows:
            mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
            qm = ctx.ik(group, pose_at(*mid, 0.0), tool=tool, seed=q, tol_xyz=0.002, free_roll=True)
            if qm is None:
                continue
            for end in (a, b):
                line = _densify([mid, end], step)
                got = _track(ctx, group, tool, [pose_at(y, z, 0.0) for y, z in line], qm)
                cut.append(line[max(0, len(got) - 1)])
            q = qm
        if len(cut) < 2:
            continue
        sweep = _densify(cut, step)
        path = sweep + _densify([cut[-1], finish_at], step)[1:]
        first = ctx.ik(group, pose_at(*path[0], 0.0), tool=tool, seed=q, tol_xyz=0.002, free_roll=True)
        if first is None:
            continue
        seeds = _track(ctx, group, tool, [pose_at(y, z, 0.0) for y, z in path], first)
        if len(seeds) < len(path):
            continue
        length = sum(math.dist(cut[i], cut[i + 1]) for i in range(0, len(cut), 2))
        if best is None or length > best[0] + 1e-6:
            best = (length, (cut, sweep, seeds[:len(sweep)]))
        if length >= full - 1e-6:
            break
    return None if best is None else best[1]


def _reconfigure(ctx: SkillContext, group: str, tool: tuple[str, str], joints: list[str],
                 loop: _Loop, here: tuple[float, float], there: tuple[float, float],
                 q_there: np.ndarray, pose_at: Any) -> str:
    """Back off the surface, change arm configuration in free space, come back over the
    first point of the sweep (every motion collision-checked); '' when done."""
    m = ctx.move_tool(group, pose_at(*here, -CLEARANCE), tool=tool)
    if not m.ok:
        return f"cannot back off the surface to change arm configuration: {m.message}"
    q_up = ctx.ik(group, pose_at(*there, -CLEARANCE), tool=tool, seed=q_there, tol_xyz=0.002, free_roll=True)
    if q_up is None:
        return "no configuration above the first row"
    q_now = ctx.positions(joints)
    n = max(2, int(np.ceil(float(np.max(np.abs(q_up - q_now))) / 0.02)))
    m = ctx.move(joints, np.linspace(q_now, q_up, n))
    if not m.ok:
        return f"changing arm configuration {m.message}"
    loop.q = q_up
    loop.depth = -CLEARANCE
    for k in range(1, 11):
        depth = -CLEARANCE + (CLEARANCE + DEPTH[0]) * k / 10
        sol = _solve(ctx, group, tool, pose_at(*there, depth), loop.q, loop.q)
        if sol is None or not ctx.move(joints, np.array([loop.q, sol])).ok:
            return "cannot come back to the surface"
        loop.q = sol
    loop.depth = DEPTH[0]
    return ""
def _footprint(ctx: SkillContext, tool: tuple[str, str], surface: Any, start: Any
               ) -> np.ndarray:
    """The tool object's extent along the surface's y and z at the start pose."""
    lo, hi = ctx.extent(tool[0])
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    obj = ctx.object_pose(tool[0])
    frame = ctx.frame_pose(tool[0], tool[1])
    # the object where it will be when its tool frame is at ``start``
    at = compose(start, compose(invert(frame), obj))
    world = corners @ quat_to_matrix(at[1]).T + at[0]
    local = (world - surface[0]) @ quat_to_matrix(surface[1])
    return local.max(axis=0) - local.min(axis=0)


def _rows(size: np.ndarray, foot: np.ndarray, at_least: int) -> tuple[int, bool]:
    """(rows, sweep along y) needing the fewest rows, overlapping by 20 %."""
    def need(across: float, width: float) -> int:
        return max(1, math.ceil((across - width) / (0.8 * width)) + 1) if width < across else 1

    by_y = need(float(size[2]), float(foot[2]))
    by_z = need(float(size[1]), float(foot[1]))
    horizontal = by_y <= by_z
    return max(at_least, by_y if horizontal else by_z), horizontal


def _pattern(lo: np.ndarray, hi: np.ndarray, foot: np.ndarray, rows: int,
             horizontal: bool) -> list[tuple[float, float]]:
    """Row end points in the surface's (y, z), the tool inset by half its footprint."""
    ylo, yhi = lo[1] + foot[1] / 2, hi[1] - foot[1] / 2
    zlo, zhi = lo[2] + foot[2] / 2, hi[2] - foot[2] / 2
    out: list[tuple[float, float]] = []
    for r in range(rows):
        t = r / (rows - 1) if rows > 1 else 0.5
        if horizontal:
            z = float(zhi - t * (zhi - zlo))
            ends = [(float(yhi), z), (float(ylo), z)]
        else:
            y = float(yhi - t * (yhi - ylo))
            ends = [(y, float(zhi)), (y, float(zlo))]
        out += ends if r % 2 == 0 else ends[::-1]
    return out


def _at_row_end(y: float, z: float, pattern: list[tuple[float, float]]) -> bool:
    return any(abs(y - a) < 1e-6 and abs(z - b) < 1e-6 for a, b in pattern)


def _densify(points: list[tuple[float, float]], step: float) -> list[tuple[float, float]]:
    out = [points[0]]
    for a, b in zip(points, points[1:], strict=False):
        d = math.hypot(b[0] - a[0], b[1] - a[1])
        n = max(1, math.ceil(d / step))
        out += [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)
                for k in range(1, n + 1)]
    return out
