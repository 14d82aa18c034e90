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
from typing import Any

import numpy as np

from tasp_cli.skills.protocol import SkillContext, SkillOutcome
from tasp_cli.world.transforms import as_pose, compose, invert, quat_to_matrix

#: Commanded depth limits, m (negative: off the surface).
DEPTH = (-0.01, 0.03)
#: PI gains of the force loop, m per N per control step (for a contact stiffness of a
#: few kN/m, as a felt pad has).
KP, KI = 1.0e-4, 1.0e-4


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
    quat = start[1]
    end = ctx.termination if ctx.termination is not None else start
    end_plane = compose(invert(surface), end)[0]
    start_plane = compose(invert(surface), start)[0]

    def pose_at(y: float, z: float, depth: float) -> Any:
        return compose(surface, as_pose((float(hi[0]) - depth, y, z)))[0], quat

    dt = 1.0 / rate
    state = {"q": ctx.positions(joints), "depth": DEPTH[0], "integral": 0.0}
    stats = {"steps": 0, "in_band": 0, "force_sum": 0.0}

    def go(y: float, z: float) -> str:
        sol = ctx.ik(group, pose_at(y, z, state["depth"]), tool=tool, seed=state["q"],
                     tol_xyz=0.002)
        if sol is None:
            return f"the arm cannot reach the board at ({y:.2f}, {z:.2f})"
        m = ctx.drive(joints, sol, dt)
        state["q"] = sol
        return "" if m.ok else f"wiping {m.message}"

    def regulate() -> float:
        force = ctx.normal_force(tool[0], board)
        err = target - force
        state["integral"] = float(np.clip(state["integral"] + err * dt, -20.0, 20.0))
        state["depth"] = float(np.clip(state["depth"] + KP * err + KI * state["integral"],
                                       *DEPTH))
        return force

    covered = ctx.coverage(board)
    # lift off, go to the first corner of the pattern, press, sweep, then go to the end
    lead = _densify([(float(start_plane[1]), float(start_plane[2])), pattern[0]], speed * dt)
    for y, z in lead:
        if why := go(y, z):
            return SkillOutcome.failure(why, coverage=round(covered, 3))
    for _ in range(int(2 * rate)):
        if band[0] <= regulate() <= band[1]:
            break
        if why := go(*pattern[0]):
            return SkillOutcome.failure(why, coverage=round(covered, 3))
    here = pattern[0]
    for y, z in _densify(pattern, speed * dt):
        here = (y, z)
        regulate()
        if why := go(y, z):
            return SkillOutcome.failure(why, coverage=round(covered, 3))
        force = ctx.normal_force(tool[0], board)
        stats["steps"] += 1
        stats["force_sum"] += force
        if band[0] <= force <= band[1]:
            stats["in_band"] += 1
            covered = ctx.mark_coverage(tool[0], board)
        if covered >= goal and stats["steps"] > 1 and _at_row_end(y, z, pattern):
            break
    state["depth"] = 0.0
    for y, z in _densify([here, (float(end_plane[1]), float(end_plane[2]))],
                         speed * dt):
        if why := go(y, z):
            return SkillOutcome.failure(why, coverage=round(covered, 3))
    n = max(1, stats["steps"])
    data = {"coverage": round(covered, 3), "rows": rows, "mean_force": round(
        stats["force_sum"] / n, 2), "in_band": round(stats["in_band"] / n, 3)}
    if covered < goal:
        return SkillOutcome.failure(f"covered {covered:.0%} of {board}, below {goal:.0%}",
                                    **data)
    return SkillOutcome.success(f"covered {covered:.0%} of {board} at a mean "
                                f"{data['mean_force']} N", **data)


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
