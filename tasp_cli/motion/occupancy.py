"""An occupancy grid from the world's own collision geometry, in the robot's height
band.

Why not AABBs: a rotated body's axis-aligned box is much larger than the body, and
the doorway leaves only 15 cm either side of Spot. Each collision shape (box,
cylinder, sphere, convex mesh) is turned into its corner points in the world, the
solid is clipped to the band [z_lo, z_hi] the robot occupies, and the clipped
solid's outline on the floor (the convex hull of the clipped points) is rasterized.
So the floor under the robot is not an obstacle, a shelf above it is not either, and
a board on the wall is one if the robot's arm is at its height.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tasp_cli.motion.grid import OccupancyGrid, convex_hull

_GEOM_SPHERE, _GEOM_BOX, _GEOM_CYLINDER, _GEOM_MESH, _GEOM_PLANE, _GEOM_CAPSULE = 2, 3, 4, 5, 6, 7
_RING = 16
Points = NDArray[np.float64]


def _pb() -> Any:
    from tasp_cli.world._pb import p

    return p


def _rot(q: Any) -> NDArray[np.float64]:
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _prism(radius: float, half: float) -> Points:
    """A polygonal prism along z that contains the cylinder (circumscribed ring)."""
    r = radius / math.cos(math.pi / _RING)
    a = np.arange(_RING) * 2 * math.pi / _RING
    ring = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    return np.vstack([np.column_stack([ring, np.full(_RING, z)]) for z in (-half, half)])


def _local_points(p: Any, cid: int, body: int, link: int, data: tuple) -> Points | None:
    """Points whose convex hull contains the shape, in its collision frame."""
    kind, dims = data[2], data[3]
    if kind == _GEOM_BOX:
        h = np.asarray(dims, dtype=float) / 2
        return np.array([[sx * h[0], sy * h[1], sz * h[2]] for sx in (-1, 1)
                         for sy in (-1, 1) for sz in (-1, 1)])
    if kind == _GEOM_CYLINDER:
        return _prism(float(dims[1]), float(dims[0]) / 2)
    if kind == _GEOM_CAPSULE:
        return _prism(float(dims[1]), float(dims[0]) / 2 + float(dims[1]))
    if kind == _GEOM_SPHERE:
        return _prism(float(dims[0]), float(dims[0]))
    if kind == _GEOM_MESH:
        try:
            n, verts = p.getMeshData(body, link, physicsClientId=cid)
        except Exception:   # pybullet raises a bare error for some compound shapes
            return None
        return np.asarray(verts, dtype=float) if n else None
    return None


def _com_frame(p: Any, cid: int, body: int, link: int) -> tuple[Any, Any]:
    # getCollisionShapeData gives shape frames relative to the link's inertial frame
    if link < 0:
        return p.getBasePositionAndOrientation(body, physicsClientId=cid)
    st = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=cid)
    return st[0], st[1]


def body_solids(body: int, cid: int) -> Iterator[Points]:
    """World points of each collision shape of ``body`` (convex hull = the shape);
    a shape of unknown kind falls back to its link's world AABB corners."""
    p = _pb()
    for link in range(-1, p.getNumJoints(body, physicsClientId=cid)):
        shapes = p.getCollisionShapeData(body, link, physicsClientId=cid)
        if not shapes:
            continue
        pos, quat = _com_frame(p, cid, body, link)
        rl, tl = _rot(quat), np.asarray(pos, dtype=float)
        for data in shapes:
            if data[2] == _GEOM_PLANE:
                continue
            pts = _local_points(p, cid, body, link, data) if len(shapes) == 1 else None
            if pts is None:           # compound link shapes: pybullet's data is unreliable
                lo, hi = (np.asarray(v, dtype=float) for v in
                          p.getAABB(body, link, physicsClientId=cid))
                yield np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                                for z in (lo[2], hi[2])])
                break
            rs, ts = _rot(data[6]), np.asarray(data[5], dtype=float)
            yield (pts @ rs.T + ts) @ rl.T + tl


def band_outline(points: Points, z_lo: float, z_hi: float,
                 min_overlap: float = 1e-4) -> Points | None:
    """The floor outline of (convex hull of ``points``) clipped to z in [z_lo, z_hi],
    or None when the solid overlaps the band by less than ``min_overlap`` (a floor
    whose top touches the band's bottom is not an obstacle)."""
    z = points[:, 2]
    if z.max() < z_lo + min_overlap or z.min() > z_hi - min_overlap:
        return None
    keep = [points[(z >= z_lo) & (z <= z_hi), :2]]
    a_idx, b_idx = np.triu_indices(len(points), k=1)
    a, b = points[a_idx], points[b_idx]
    for plane in (z_lo, z_hi):
        da, db = a[:, 2] - plane, b[:, 2] - plane
        cross = (da * db) < 0
        if cross.any():
            t = da[cross] / (da[cross] - db[cross])
            keep.append(a[cross, :2] + t[:, None] * (b[cross, :2] - a[cross, :2]))
    pts = np.vstack(keep)
    return convex_hull(pts) if len(pts) else None


#: What lies no higher than this above the bottom of the robot is floor: the world
#: allows the base links to touch objects below them within the same margin.
FLOOR_MARGIN = 0.02


def robot_band(world: Any) -> tuple[float, float]:
    """z range of the robot's collision geometry (and of what it holds) as posed now,
    its bottom raised by FLOOR_MARGIN (the floor, padded, touches the feet)."""
    p = _pb()
    cid, robot = world.client, world.robot
    lo, hi = math.inf, -math.inf
    bodies = [(robot, range(-1, p.getNumJoints(robot, physicsClientId=cid)))]
    for name in world.attached():
        b = world.body_of(name)
        bodies.append((b, range(-1, p.getNumJoints(b, physicsClientId=cid))))
    for body, links in bodies:
        for link in links:
            if not p.getCollisionShapeData(body, link, physicsClientId=cid):
                continue
            a, z = p.getAABB(body, link, physicsClientId=cid)
            lo, hi = min(lo, a[2]), max(hi, z[2])
    if not math.isfinite(lo):
        raise ValueError("the robot has no collision geometry")
    return lo + FLOOR_MARGIN, hi


def world_occupancy(world: Any, *, resolution: float = 0.05,
                    band: tuple[float, float] | None = None,
                    exclude: Collection[str] = (),
                    window: tuple[ArrayLike, ArrayLike] | None = None) -> OccupancyGrid:
    """The grid over the world's objects (not the robot, nor what it holds, nor
    ``exclude``), one layer per object, for the robot's height band by default.

    ``window`` (x, y lo and hi) limits the grid to that part of the world, and the
    objects drawn to those that reach into it: a walk between two places in a large
    world need not pay for the whole floor. Cells stay aligned to multiples of the
    resolution, so a windowed grid is a sub-grid of the whole one."""
    z_lo, z_hi = band if band is not None else robot_band(world)
    held = set(world.attached())
    names = [n for n in world.object_names() if n not in held and n not in exclude]
    if not names:
        raise ValueError("the world has no objects to build a grid from")
    boxes = {n: world.aabb(n) for n in names}
    lo = np.min([np.asarray(b[0], dtype=float) for b in boxes.values()], axis=0)[:2]
    hi = np.max([np.asarray(b[1], dtype=float) for b in boxes.values()], axis=0)[:2]
    if window is not None:
        lo = np.maximum(lo, np.asarray(window[0], dtype=float)[:2])
        hi = np.minimum(hi, np.asarray(window[1], dtype=float)[:2])
        if np.any(hi <= lo):
            raise ValueError("the navigation window lies outside the world")
        names = [n for n in names
                 if np.all(np.asarray(boxes[n][0], dtype=float)[:2] <= hi)
                 and np.all(np.asarray(boxes[n][1], dtype=float)[:2] >= lo)]
    grid = OccupancyGrid.covering(lo, hi, resolution)
    for n in names:
        for pts in body_solids(world.body_of(n), world.client):
            outline = band_outline(pts, z_lo, z_hi)
            if outline is not None and len(outline) >= 1:
                grid.add_polygon(n, outline)
    return grid
