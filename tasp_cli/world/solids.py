"""The world points of a body's collision shapes, read from PyBullet.

Why points and not AABBs: a rotated body's axis-aligned box is much larger than the
body (the motion layer's occupancy grid needs the real outline: a doorway may leave
only 15 cm either side of the robot). Each collision shape (box, cylinder, sphere,
convex mesh) becomes points whose convex hull contains it, in the world frame.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tasp_cli.world._pb import p
from tasp_cli.world.transforms import unit_quat_matrix

_GEOM_SPHERE, _GEOM_BOX, _GEOM_CYLINDER, _GEOM_MESH, _GEOM_PLANE, _GEOM_CAPSULE = 2, 3, 4, 5, 6, 7
_RING = 16
Points = NDArray[np.float64]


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
    for link in range(-1, p.getNumJoints(body, physicsClientId=cid)):
        shapes = p.getCollisionShapeData(body, link, physicsClientId=cid)
        if not shapes:
            continue
        pos, quat = _com_frame(p, cid, body, link)
        rl, tl = unit_quat_matrix(quat), np.asarray(pos, dtype=float)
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
            rs, ts = unit_quat_matrix(data[6]), np.asarray(data[5], dtype=float)
            yield (pts @ rs.T + ts) @ rl.T + tl


def z_range(bodies: Sequence[int], cid: int) -> tuple[float, float]:
    """The z range of the links with collision geometry of ``bodies`` as posed now
    (inf, -inf when none has any)."""
    lo, hi = math.inf, -math.inf
    for body in bodies:
        for link in range(-1, p.getNumJoints(body, physicsClientId=cid)):
            if not p.getCollisionShapeData(body, link, physicsClientId=cid):
                continue
            a, z = p.getAABB(body, link, physicsClientId=cid)
            lo, hi = min(lo, a[2]), max(hi, z[2])
    return lo, hi
