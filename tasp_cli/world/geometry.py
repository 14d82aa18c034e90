"""Manifest shapes -> one PyBullet multi-shape body; local bounding boxes.

Why one body per object (or per static model), each shape a fixed link: a contact
then names the object *and* the shape that was hit (``open.shape0``), which is what
blame reports, and every shape keeps its own collision frame. Meshes go through
the guarded loader (``meshload.py``; trimesh, imported only when a mesh is used: it
costs 0.6 s) and become a convex
``GEOM_MESH`` from vertices, as PyBullet would hull them anyway. Padding grows the
primitive sizes (and pushes hull vertices outward for meshes), so a padded check is
an ordinary contact query at no cost per check.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tasp_cli.manifest.common import BoxShape, CylinderShape, MeshShape, SphereShape
from tasp_cli.world._pb import p
from tasp_cli.world.transforms import Array, quat_to_matrix, rpy_to_quat

DEFAULT_RGBA = (0.7, 0.7, 0.7, 1.0)


@dataclass(frozen=True)
class BodyGeometry:
    """A created body and its bounding box in its own frame (padding included)."""

    body: int
    n_shapes: int
    local_lo: Array
    local_hi: Array


class MeshCache:
    """Meshes loaded once per world build, scaled; hull vertices for collision."""

    def __init__(self, resolve: Callable[[str], Path]) -> None:
        self._resolve = resolve
        self._cache: dict[tuple[str, tuple[float, float, float]], Any] = {}

    def get(self, shape: MeshShape) -> Any:
        scale = shape.scale if isinstance(shape.scale, tuple) else (shape.scale,) * 3
        key = (shape.mesh, tuple(float(s) for s in scale))
        if key not in self._cache:
            from tasp_cli.world.meshload import load_mesh

            self._cache[key] = load_mesh(self._resolve(shape.mesh), key[1])
        return self._cache[key]


def _hull_vertices(mesh: Any, padding: float) -> Array:
    """Convex hull vertices, each moved so that every face through it moves out by
    ``padding`` (a box grows by padding on every side, as a padded primitive does;
    vertex normals would grow a corner by padding/sqrt(3) only)."""
    hull = mesh.convex_hull
    verts = np.asarray(hull.vertices, dtype=float)
    if padding <= 0:
        return verts
    normals = np.asarray(hull.face_normals, dtype=float)
    incident: list[list[int]] = [[] for _ in range(len(verts))]
    for f, face in enumerate(np.asarray(hull.faces)):
        for v in face:
            incident[v].append(f)
    out = verts.copy()
    for v, faces in enumerate(incident):
        n = normals[faces]
        delta = np.linalg.lstsq(n, np.full(len(faces), padding), rcond=None)[0]
        norm = float(np.linalg.norm(delta))
        if norm > 3 * padding:  # a needle-sharp vertex: cap the growth
            delta *= 3 * padding / norm
        out[v] += delta
    return out


def _extent(shape: Any, padding: float, meshes: MeshCache) -> tuple[Array, Array]:
    """Bounding box of one shape in its own frame."""
    if isinstance(shape, BoxShape):
        h = np.asarray(shape.box, dtype=float) / 2 + padding
        return -h, h
    if isinstance(shape, CylinderShape):
        r, hl = shape.cylinder.radius + padding, shape.cylinder.length / 2 + padding
        return np.array([-r, -r, -hl]), np.array([r, r, hl])
    if isinstance(shape, SphereShape):
        r = shape.sphere + padding
        return np.full(3, -r), np.full(3, r)
    verts = _hull_vertices(meshes.get(shape), padding)
    return verts.min(axis=0), verts.max(axis=0)


def collision_shape(cid: int, shape: Any, padding: float, meshes: MeshCache, quat: Array) -> int:
    frame = {"collisionFramePosition": list(shape.xyz),
             "collisionFrameOrientation": quat.tolist(), "physicsClientId": cid}
    if isinstance(shape, BoxShape):
        he = [s / 2 + padding for s in shape.box]
        return p.createCollisionShape(p.GEOM_BOX, halfExtents=he, **frame)
    if isinstance(shape, CylinderShape):
        return p.createCollisionShape(p.GEOM_CYLINDER, radius=shape.cylinder.radius + padding,
                                      height=shape.cylinder.length + 2 * padding, **frame)
    if isinstance(shape, SphereShape):
        return p.createCollisionShape(p.GEOM_SPHERE, radius=shape.sphere + padding, **frame)
    verts = _hull_vertices(meshes.get(shape), padding)
    return p.createCollisionShape(p.GEOM_MESH, vertices=verts.tolist(), **frame)


def visual_shape(cid: int, shape: Any, meshes: MeshCache, quat: Array) -> int:
    rgba = list(shape.color) if shape.color is not None else list(DEFAULT_RGBA)
    frame = {"visualFramePosition": list(shape.xyz), "visualFrameOrientation": quat.tolist(),
             "rgbaColor": rgba, "physicsClientId": cid}
    if isinstance(shape, BoxShape):
        return p.createVisualShape(p.GEOM_BOX, halfExtents=[s / 2 for s in shape.box], **frame)
    if isinstance(shape, CylinderShape):
        return p.createVisualShape(p.GEOM_CYLINDER, radius=shape.cylinder.radius,
                                   length=shape.cylinder.length, **frame)
    if isinstance(shape, SphereShape):
        return p.createVisualShape(p.GEOM_SPHERE, radius=shape.sphere, **frame)
    mesh = meshes.get(shape)
    return p.createVisualShape(p.GEOM_MESH, vertices=np.asarray(mesh.vertices).tolist(),
                               indices=np.asarray(mesh.faces).reshape(-1).tolist(), **frame)


class BodyBuilder:
    """Creates bodies from shape lists in one client (meshes cached per builder)."""

    def __init__(self, cid: int, resolve: Callable[[str], Path]) -> None:
        self.cid = cid
        self._meshes = MeshCache(resolve)

    def build(self, shapes: Sequence[Any], padding: float, pos: Sequence[float],
              quat: Sequence[float]) -> BodyGeometry:
        cid = self.cid
        cols, vis, los, his = [], [], [], []
        for shape in shapes:
            q = rpy_to_quat(shape.rpy)
            cols.append(collision_shape(cid, shape, padding, self._meshes, q))
            vis.append(visual_shape(cid, shape, self._meshes, q))
            lo, hi = _extent(shape, padding, self._meshes)
            corners = np.array([[a, b, c] for a in (lo[0], hi[0]) for b in (lo[1], hi[1])
                                for c in (lo[2], hi[2])])
            pts = corners @ quat_to_matrix(q).T + np.asarray(shape.xyz, dtype=float)
            los.append(pts.min(axis=0))
            his.append(pts.max(axis=0))
        k = len(shapes) - 1
        body = p.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=cols[0], baseVisualShapeIndex=vis[0],
            basePosition=list(pos), baseOrientation=list(quat),
            linkMasses=[0.0] * k, linkCollisionShapeIndices=cols[1:],
            linkVisualShapeIndices=vis[1:], linkPositions=[[0.0, 0.0, 0.0]] * k,
            linkOrientations=[[0.0, 0.0, 0.0, 1.0]] * k,
            linkInertialFramePositions=[[0.0, 0.0, 0.0]] * k,
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]] * k,
            linkParentIndices=[0] * k, linkJointTypes=[p.JOINT_FIXED] * k,
            linkJointAxis=[[0.0, 0.0, 1.0]] * k, physicsClientId=cid)
        return BodyGeometry(body, len(shapes), np.min(los, axis=0), np.max(his, axis=0))


def world_aabb(local_lo: Array, local_hi: Array, pos: Array, quat: Array) -> tuple[Array, Array]:
    """A conservative world AABB of a local box placed at (pos, quat)."""
    r = quat_to_matrix(quat)
    c = (local_lo + local_hi) / 2
    h = (local_hi - local_lo) / 2
    centre = pos + r @ c
    half = np.abs(r) @ h
    return centre - half, centre + half
