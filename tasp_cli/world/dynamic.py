"""Bodies of the physics world: dynamic objects with mass, articulated sim models.

Why not the planning world's bodies: those are all static (mass 0) and articulated
objects are swapped static slabs. Here a movable object is a dynamic multibody whose
shapes are fixed links carrying mass in proportion to their volume (so a knife's
heavy handle and thin blade balance as they should), and an articulated object with a
``sim_model`` is its URDF with the real joint. The shape builders themselves are the
planning world's (``tasp_cli.world.geometry``), so both worlds agree on geometry.

Convention: a dynamic body's base centre of mass is the object's own frame, so the
pose PyBullet reports for it *is* the object pose (PyBullet poses bases by their centre
of mass; keeping the two equal avoids a class of silent offsets).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tasp_cli.manifest.common import BoxShape, CylinderShape, SphereShape
from tasp_cli.world._pb import p, quiet
from tasp_cli.world.geometry import BodyBuilder, MeshCache, collision_shape, visual_shape
from tasp_cli.world.transforms import PoseT, compose, invert, rpy_to_quat


def shape_volume(shape: Any) -> float:
    """Volume of a manifest shape, m^3 (a mesh counts as its bounding box)."""
    if isinstance(shape, BoxShape):
        return float(np.prod(shape.box))
    if isinstance(shape, CylinderShape):
        return math.pi * shape.cylinder.radius ** 2 * shape.cylinder.length
    if isinstance(shape, SphereShape):
        return 4.0 / 3.0 * math.pi * shape.sphere ** 3
    return 1e-4


class DynamicBuilder:
    """Creates bodies in one physics client: static ones through the planning world's
    :class:`BodyBuilder`, dynamic ones here."""

    def __init__(self, cid: int, resolve: Callable[[str], Path]) -> None:
        self.cid = cid
        self.static = BodyBuilder(cid, resolve)
        self._meshes = MeshCache(resolve)

    def build_static(self, shapes: Sequence[Any], pose: PoseT) -> int:
        return self.static.build(shapes, 0.0, pose[0], pose[1]).body

    def build_dynamic(self, shapes: Sequence[Any], mass: float, pose: PoseT) -> int:
        """A free body of total ``mass`` kg: shape 0 is the base, the others fixed links."""
        cid = self.cid
        vols = np.array([max(shape_volume(s), 1e-9) for s in shapes])
        masses = mass * vols / vols.sum()
        cols, vis = [], []
        for s in shapes:
            q = rpy_to_quat(s.rpy)
            cols.append(collision_shape(cid, s, 0.0, self._meshes, q))
            vis.append(visual_shape(cid, s, self._meshes, q))
        k = len(shapes) - 1
        body = p.createMultiBody(
            baseMass=float(masses[0]), baseCollisionShapeIndex=cols[0],
            baseVisualShapeIndex=vis[0], basePosition=pose[0].tolist(),
            baseOrientation=pose[1].tolist(), linkMasses=[float(m) for m in masses[1:]],
            linkCollisionShapeIndices=cols[1:], linkVisualShapeIndices=vis[1:],
            linkPositions=[[0.0, 0.0, 0.0]] * k, linkOrientations=[[0.0, 0.0, 0.0, 1.0]] * k,
            linkInertialFramePositions=[list(s.xyz) for s in shapes[1:]],
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]] * k,
            linkParentIndices=[0] * k, linkJointTypes=[p.JOINT_FIXED] * k,
            linkJointAxis=[[0.0, 0.0, 1.0]] * k, physicsClientId=cid)
        for link in range(-1, k):
            p.changeDynamics(body, link, lateralFriction=0.8, spinningFriction=0.001,
                             rollingFriction=0.0005, physicsClientId=cid)
        return body

    def load_articulated(self, urdf: Path, pose: PoseT) -> int:
        """An articulated sim model, fixed base, its base frame at ``pose``."""
        cid = self.cid
        with quiet():
            body = p.loadURDF(str(urdf), useFixedBase=True, physicsClientId=cid)
        dyn = p.getDynamicsInfo(body, -1, physicsClientId=cid)
        com = compose(pose, (np.asarray(dyn[3], dtype=float), np.asarray(dyn[4], dtype=float)))
        p.resetBasePositionAndOrientation(body, com[0].tolist(), com[1].tolist(),
                                          physicsClientId=cid)
        return body


def joint_index(cid: int, body: int, name: str) -> int:
    for j in range(p.getNumJoints(body, physicsClientId=cid)):
        if p.getJointInfo(body, j, physicsClientId=cid)[1].decode() == name:
            return j
    raise KeyError(f"the sim model has no joint '{name}'")


def link_com_pose(cid: int, body: int, link: int) -> PoseT:
    """The centre-of-mass frame of a link (what constraints are expressed in)."""
    if link == -1:
        pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=cid)
    else:
        s = p.getLinkState(body, link, computeForwardKinematics=1, physicsClientId=cid)
        pos, quat = s[0], s[1]
    return np.asarray(pos, dtype=float), np.asarray(quat, dtype=float)


def fixed_constraint(cid: int, parent: int, parent_link: int, child: int, child_link: int,
                     max_force: float) -> int:
    """Weld two links at their current relative pose (a grasp, a hand on a handle)."""
    pa = link_com_pose(cid, parent, parent_link)
    ch = link_com_pose(cid, child, child_link)
    rel = compose(invert(pa), ch)
    c = p.createConstraint(parent, parent_link, child, child_link, p.JOINT_FIXED, [0, 0, 0],
                           rel[0].tolist(), [0, 0, 0], rel[1].tolist(), [0, 0, 0, 1],
                           physicsClientId=cid)
    p.changeConstraint(c, maxForce=max_force, physicsClientId=cid)
    return c
