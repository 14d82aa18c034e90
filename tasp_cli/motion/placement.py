"""Stable placements of a held object on a surface, packed against what stands there.

Why packed: on a surface several objects must share (blocks onto a plate, jars onto a
shelf), uniform draws scatter the first placements and split the free space into gaps
too small for the last object, although a tight arrangement holds them all. So the
free cells of a lattice of the object's footprint plus the clearance gap, centred on
the region (the grid rule of bin packing), are offered: equal objects set on it leave
whole cells free for the next, whichever cells the robot could reach from where it
stood. Lattice cells, nearest the arm first, alternate with uniform draws, nearest the
arm too, so a step's few tries still have other choices when something off the
lattice is in the way or the cells are hard to reach.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tasp_cli.world.scene import World
from tasp_cli.world.transforms import (
    PoseT,
    planar,
    quat_mul,
    quat_to_matrix,
    quat_to_rpy,
    yaw_quat,
)

#: Cells per axis at most (a lattice is enumerated whole; a large surface keeps its
#: centre's cells).
MAX_CELLS = 64
#: Lattice cells are this much wider than the footprint and its gap, so neighbours on
#: the lattice keep the gap despite rounding.
SLACK = 0.001

Box = tuple[np.ndarray, np.ndarray]


def rested_extent(world: World, name: str, quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The object's extent about its origin, oriented ``quat``: the corners of its box in
    its own frame, turned to ``quat``. Why not its world box turned back: the world box
    of a turned object is larger than the object, and turning that box grows it again
    (a 7 cm block standing at 50 degrees measured 14 cm), so a crowded surface looked
    full."""
    lo, hi = world.local_box(name)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    rested = corners @ quat_to_matrix(quat).T
    return rested.min(axis=0), rested.max(axis=0)


class _Footprint:
    """One draw's box at its quarter turn, tested at many surface positions at once."""

    def __init__(self, surface: PoseT, corners: np.ndarray, z: float, bottom: float,
                 avoid: Sequence[Box], gap: float) -> None:
        self.rot = quat_to_matrix(surface[1])
        self.origin = np.asarray(surface[0], dtype=float)
        self.corners, self.z, self.bottom, self.gap = corners, z, bottom, gap
        self.lo = np.array([b[0] for b in avoid], dtype=float).reshape(-1, 3)
        self.hi = np.array([b[1] for b in avoid], dtype=float).reshape(-1, 3)

    def world(self, xy: np.ndarray) -> np.ndarray:
        """World positions of the object's origin at surface positions ``xy`` (K, 2)."""
        local = np.column_stack([xy, np.full(len(xy), self.z)])
        pos = local @ self.rot.T + self.origin
        pos[:, 2] += self.bottom + 1e-3
        return pos

    def free(self, xy: np.ndarray) -> np.ndarray:
        """Which positions keep the box ``gap`` clear of every avoided box."""
        pts = self.corners[None, :, :] + self.world(xy)[:, None, :]
        lo, hi = pts.min(axis=1) - self.gap, pts.max(axis=1) + self.gap
        hit = np.all((lo[:, None, :] < self.hi[None]) & (self.lo[None] < hi[:, None, :]),
                     axis=2)
        return ~np.any(hit, axis=1)


class _Lattice:
    """The centres of a grid of one footprint over the region, each cell the footprint
    and its gap wide, centred on the region: equal objects set on it fill the region
    row by row whichever cells the earlier ones took."""

    def __init__(self, centre: tuple[float, float], half: tuple[float, float],
                 size: tuple[float, float], gap: float) -> None:
        self.centre, self.half, self.size, self.gap = centre, half, size, gap

    def cells(self, turn: int) -> np.ndarray:
        """Every cell's centre (K, 2) for the footprint at ``turn`` quarter turns."""
        size = self.size if turn % 2 == 0 else self.size[::-1]
        axes = []
        for axis in (0, 1):
            pitch = size[axis] + self.gap + SLACK
            count = min(int(2.0 * self.half[axis] // pitch) + 1, MAX_CELLS)
            start = self.centre[axis] - (count - 1) * pitch / 2.0
            axes.append(start + pitch * np.arange(count))
        xs, ys = np.meshgrid(axes[0], axes[1], indexing="ij")
        return np.column_stack([xs.ravel(), ys.ravel()])


@dataclass(frozen=True)
class _Surface:
    """What every pose on one surface shares: the held object's upright part and box,
    the region its origin may take, and what it must keep clear of."""

    pose: PoseT
    xyz: tuple[float, float, float]
    half: tuple[float, float]          # the origin's range about xyz, in the surface frame
    tilt: np.ndarray
    corners: np.ndarray
    bottom: float
    avoid: Sequence[Box]
    gap: float

    def footprint(self, turn: int) -> tuple[_Footprint, np.ndarray]:
        """The box at ``turn`` quarter turns of the surface's frame, and its orientation."""
        yaw = yaw_quat(float(planar(self.pose)[2]) + turn * math.pi / 2.0)
        fp = _Footprint(self.pose, self.corners @ quat_to_matrix(yaw).T, self.xyz[2],
                        self.bottom, self.avoid, self.gap)
        return fp, quat_mul(yaw, self.tilt)


def _surface(world: World, surface_obj: str, held: str, region: Any, rest_quat: np.ndarray,
             avoid: Sequence[Box], gap: float) -> _Surface:
    size, xyz, margin = region
    rest = np.asarray(rest_quat, dtype=float)
    _, _, yaw_now = quat_to_rpy(rest)
    # the object's upright part, its yaw taken out: a placement is square to the
    # surface's frame (quarter turns of it), whatever yaw the object rested at, so
    # that boxes set down side by side leave each other the most room
    tilt = quat_mul(yaw_quat(-float(yaw_now)), rest)
    lo, hi = rested_extent(world, held, tilt)
    reach = float(max(hi[0] - lo[0], hi[1] - lo[1])) / 2.0
    half = (max(size[0] / 2.0 - margin - reach, 0.0), max(size[1] / 2.0 - margin - reach, 0.0))
    # the rested box's corners (world-aligned at ``tilt``); a pose turns them about z
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    return _Surface(world.object_pose(surface_obj), tuple(xyz), half, tilt, corners,
                    float(-lo[2]), avoid, gap)


def placement_poses(world: World, surface_obj: str, held: str, rng: np.random.Generator,
                    n: int, *, region: tuple[tuple[float, float], tuple[float, float, float],
                                             float], rest_quat: np.ndarray,
                    avoid: Sequence[Box] = (), gap: float = 0.01, draws: int = 10,
                    toward: np.ndarray | None = None) -> list[PoseT]:
    """Up to ``n`` stable poses of ``held`` drawn on a surface: uniform in its region
    less its margin and the object's half footprint, upright as it rested (``rest_quat``,
    its orientation when it last stood on something), yaw in quarter turns of the
    surface's frame, its bottom on the surface. ``region`` is (size, xyz, margin) in the
    surface's frame. With ``toward`` (a world point: the arm's root), up to ``n`` free
    lattice cells (see the module docstring), nearest ``toward`` at the quarter turn
    nearest the object's yaw now, alternate with the draws, nearest ``toward`` too.

    Why ``avoid``: on a crowded surface most uniform draws land on objects already
    there, and each such draw costs a full IK with restarts before it is refused. A
    draw whose box (``gap`` wider) overlaps one of the ``avoid`` boxes (world AABBs of
    the objects standing around) is skipped for free; at most ``draws`` x ``n`` draws
    are made, so a full surface returns fewer poses (none: no room left)."""
    s = _surface(world, surface_obj, held, region, rest_quat, avoid, gap)
    drawn: list[PoseT] = []
    for _ in range(max(n, draws * n if avoid else n)):
        if len(drawn) >= n:
            break
        u = rng.uniform(-1.0, 1.0, size=2)
        fp, q = s.footprint(int(rng.integers(0, 4)))
        xy = np.array([s.xyz[0] + u[0] * s.half[0], s.xyz[1] + u[1] * s.half[1]])
        if avoid and not fp.free(xy[None])[0]:
            continue
        drawn.append((fp.world(xy[None])[0], q))
    if toward is None:
        return drawn
    quat_now = world.object_pose(held)[1]
    return _alternate(_lattice_poses(s, quat_now, n, toward), _nearest_first(drawn, toward))


def _alternate(first: list[PoseT], second: list[PoseT]) -> list[PoseT]:
    """first[0], second[0], first[1], ...: a step's few tries take both kinds, so a
    surface whose lattice cells are all hard to reach (the front row of a low cubby)
    still gets the draws' variety."""
    out: list[PoseT] = []
    for a, b in itertools.zip_longest(first, second):
        out += [x for x in (a, b) if x is not None]
    return out


def _turns(s: _Surface, quat_now: np.ndarray) -> list[int]:
    """The quarter turns, the one nearest the held object's yaw now first, the opposite
    one last: the hand turns the least to set it down so, and a wrist near its limit
    often cannot turn a half turn more."""
    yaw = float(quat_to_rpy(quat_now)[2]) - float(planar(s.pose)[2])
    k0 = round(yaw / (math.pi / 2.0)) % 4
    return [k0, (k0 + 1) % 4, (k0 + 3) % 4, (k0 + 2) % 4]


def _lattice_poses(s: _Surface, quat_now: np.ndarray, n: int, toward: np.ndarray
                   ) -> list[PoseT]:
    """The free lattice cells nearest ``toward``: every cell at the quarter turn the
    hand turns least for, then every cell at the next (up to ``n``), so near cells are
    tried before another turn of the same cell."""
    lattice = _Lattice((s.xyz[0], s.xyz[1]), s.half, (float(np.ptp(s.corners[:, 0])),
                                                      float(np.ptp(s.corners[:, 1]))), s.gap)
    out: list[PoseT] = []
    for turn in _turns(s, quat_now):
        if len(out) >= n:
            break
        fp, q = s.footprint(int(turn))
        cells = lattice.cells(int(turn))
        free = cells[fp.free(cells)]
        out += _nearest_first([(p, q) for p in fp.world(free)], toward)
    return out[:n]


def _nearest_first(poses: list[PoseT], point: np.ndarray) -> list[PoseT]:
    """Poses by their distance in the plane to ``point`` (ties: as drawn)."""
    d = [float(np.hypot(*(np.asarray(pos[:2]) - np.asarray(point[:2])))) for pos, _ in poses]
    return [poses[k] for k in sorted(range(len(poses)), key=lambda k: (d[k], k))]
