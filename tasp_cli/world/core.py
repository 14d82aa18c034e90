"""The robot core both PyBullet worlds share: a client, the robot body, its joints and links.

Why one core: the planning world (scene.py) and the physics world (physics.py) load
the same robot from the same manifest and answer the same questions about it (a
group's joints, its tip, joint positions, link frames). Written once here, the two
give the same answers and the same error texts; the physics world adds dynamics
(motors, stepping, constraints) and the planning world adds collision roles,
attachments that follow the tip, and snapshots.

A subclass implements ``_build(lp)`` and may override :meth:`_moved` (called after
every joint reset, where held objects follow). Every call passes
``physicsClientId``: several worlds coexist in one process.
"""

from __future__ import annotations

import contextlib
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.world._pb import p, quiet
from tasp_cli.world.robot import RobotBody, named_configuration
from tasp_cli.world.transforms import Array, PoseT, as_pose, compose, invert

if TYPE_CHECKING:
    from tasp_cli.manifest.load import LoadedProblem


@dataclass(frozen=True)
class ToolJacobian:
    """:meth:`RobotCore.tool_jacobian`'s answer."""

    pos: Array
    quat: Array
    rot: Array
    linear: Array
    angular: Array


class RobotCore:
    """A DIRECT client holding one problem's robot (see the module docstring)."""

    client: int
    robot: int
    #: the loaded robot: joint and link indices, limits, groups (robot.py)
    rb: RobotBody

    def __init__(self, lp: LoadedProblem) -> None:
        with quiet():
            self.client = p.connect(p.DIRECT)
        self._finalizer = weakref.finalize(self, _disconnect, self.client)
        self._index_cache: dict[tuple[str, ...], list[int]] = {}
        try:
            self._build(lp)
        except BaseException:
            self.close()
            raise

    def _build(self, lp: LoadedProblem) -> None:
        raise NotImplementedError

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        self._finalizer()

    @property
    def closed(self) -> bool:
        return not self._finalizer.alive

    def __enter__(self) -> Any:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ groups
    def groups(self) -> list[str]:
        return list(self.rb.spec.groups) + (["base"] if self.rb.planar else [])

    def group_joints(self, group: str) -> list[str]:
        """A manifest group's joints; ``base`` is the planar base's (x, y, yaw)."""
        if group == "base" and self.rb.base_joints:
            return list(self.rb.base_joints)
        return list(self.rb.group(group).joints)

    def tip_link(self, group: str) -> str:
        tip = self.rb.group(group).tip
        if tip is None:
            raise ValueError(f"group '{group}' has no tip link")
        return tip

    def gripper_joints(self, group: str) -> list[str]:
        g = self.rb.group(group).gripper
        return list(g.joints) if g else []

    def gripper(self, group: str) -> tuple[list[str], list[float], list[float]]:
        """(joints, open values, closed values) of a group's gripper (empty if none)."""
        g = self.rb.group(group).gripper
        if g is None:
            return [], [], []
        return list(g.joints), [float(v) for v in g.open], [float(v) for v in g.closed]

    def movable_joints(self) -> list[str]:
        return self.rb.movable_names

    def named_configuration(self, name: str) -> dict[str, float]:
        return named_configuration(self.rb.spec, name)

    # ------------------------------------------------------------------ joints
    def joint_indices(self, joints: Sequence[str]) -> list[int]:
        """PyBullet joint indices of named robot joints (cached: the hot path asks)."""
        key = tuple(joints)
        idx = self._index_cache.get(key)
        if idx is None:
            try:
                idx = [self.rb.joint_index[j] for j in key]
            except KeyError as exc:
                raise KeyError(f"robot '{self.rb.spec.name}' has no joint {exc}") from None
            self._index_cache[key] = idx
        return idx

    def joint_limits(self, joints: Sequence[str]) -> tuple[Array, Array]:
        self.joint_indices(joints)
        return (np.array([self.rb.lower[j] for j in joints]),
                np.array([self.rb.upper[j] for j in joints]))

    def velocity_limits(self, joints: Sequence[str]) -> Array:
        self.joint_indices(joints)
        return np.array([self.rb.velocity[j] for j in joints])

    def acceleration_limits(self, joints: Sequence[str]) -> Array:
        """The manifest's acceleration limits (URDFs carry none)."""
        self.joint_indices(joints)
        return np.array([self.rb.spec.acceleration_of(j) for j in joints])

    def joint_is_prismatic(self, joint: str) -> bool:
        info = p.getJointInfo(self.robot, self.rb.joint_index[joint], physicsClientId=self.client)
        return bool(info[2] == p.JOINT_PRISMATIC)

    def joint_efforts(self, joints: Sequence[str]) -> list[float]:
        """The URDF effort limit of each joint (0 where the URDF gives none)."""
        return [float(p.getJointInfo(self.robot, i, physicsClientId=self.client)[10])
                for i in self.joint_indices(joints)]

    def get_positions(self, joints: Sequence[str]) -> Array:
        states = p.getJointStates(self.robot, self.joint_indices(joints),
                                  physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def set_positions(self, joints: Sequence[str], values: ArrayLike) -> None:
        """Reset joints (no dynamics); held objects follow the tip."""
        idx = self.joint_indices(joints)
        vals = np.asarray(values, dtype=float).reshape(-1, 1).tolist()
        if len(vals) != len(idx):
            raise ValueError(f"{len(idx)} joints but {len(vals)} values")
        p.resetJointStatesMultiDof(self.robot, idx, vals, physicsClientId=self.client)
        self._moved()

    def reset_raw(self, idx: Sequence[int], values: Sequence[float]) -> None:
        """Reset joints by index without moving held objects: an iterative solver's
        scratch state, restored by the caller."""
        p.resetJointStatesMultiDof(self.robot, list(idx), [[float(v)] for v in values],
                                   physicsClientId=self.client)

    def raw_positions(self, idx: Sequence[int]) -> list[float]:
        states = p.getJointStates(self.robot, list(idx), physicsClientId=self.client)
        return [s[0] for s in states]

    def tool_jacobian(self, link: int, offset: tuple[list[float], list[float]],
                      q: list[float]) -> ToolJacobian:
        """At the current joint values: the pose of a point fixed to ``link`` at
        ``offset`` (link frame), its rotation matrix, and the point's linear and angular
        Jacobians over every movable joint (``q``: their values, in index order)."""
        cid = self.client
        ls = p.getLinkState(self.robot, link, computeForwardKinematics=1, physicsClientId=cid)
        at_p, at_q = p.multiplyTransforms(ls[4], ls[5], offset[0], offset[1])
        rot = np.asarray(p.getMatrixFromQuaternion(at_q)).reshape(3, 3)
        com = np.asarray(p.getMatrixFromQuaternion(ls[1])).reshape(3, 3)
        local = (com.T @ (np.asarray(at_p) - np.asarray(ls[0]))).tolist()
        zeros = [0.0] * len(q)
        jl, ja = p.calculateJacobian(self.robot, link, local, q, zeros, zeros,
                                     physicsClientId=cid)
        return ToolJacobian(np.asarray(at_p), np.asarray(at_q), rot, np.asarray(jl),
                            np.asarray(ja))

    def _moved(self) -> None:
        """Called after every joint reset: where held objects follow the robot."""

    # ------------------------------------------------------------------ links
    def link_frame(self, link: int) -> PoseT:
        """A robot link's frame by index (URDF frame, not its centre of mass)."""
        if link == -1:  # the base's pose is its centre of mass: take the inertial offset off
            com = p.getBasePositionAndOrientation(self.robot, physicsClientId=self.client)
            return compose(as_pose(*com), invert(self.rb.base_inertial))
        s = p.getLinkState(self.robot, link, computeForwardKinematics=1,
                           physicsClientId=self.client)
        return np.array(s[4]), np.array(s[5])

    def link_pose(self, link: str) -> PoseT:
        """A robot link's frame by name in the world."""
        return self.link_frame(self.rb.link(link))

    def joint_origin(self, joint: str) -> Array:
        """Where a joint sits in the world (its child link's frame origin)."""
        return self.link_frame(self.rb.joint_index[joint])[0]

    def first_joint_position(self, group: str) -> Array:
        """Where a group's first joint sits in the world: the centre of its reach."""
        return self.joint_origin(self.group_joints(group)[0])

    def hand_link_indices(self, group: str) -> list[int]:
        """Link indices a held object may touch: the rigid hand the tip is fixed to and
        the fingers (links with geometry only)."""
        geo = set(self.rb.geometric)
        return [k for k in sorted(self.rb.gripper_links(group)) if k in geo]

    def hand_links(self, group: str) -> list[str]:
        """:meth:`hand_link_indices` as link names."""
        return [self.rb.link_name[k] for k in self.hand_link_indices(group)]

    def place_base(self, pose: PoseT) -> None:
        """Put a fixed base at a world pose (its URDF frame, not its centre of mass)."""
        com = compose(pose, self.rb.base_inertial)  # PyBullet places a base by its COM
        p.resetBasePositionAndOrientation(self.robot, com[0].tolist(), com[1].tolist(),
                                          physicsClientId=self.client)


def _disconnect(cid: int) -> None:
    with contextlib.suppress(Exception):  # interpreter shutting down, client gone
        p.disconnect(physicsClientId=cid)
