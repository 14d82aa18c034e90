"""The geometric world of one problem: a PyBullet DIRECT client with the robot and objects.

Refinement asks this world thousands of questions per second (is this configuration
free, what is in the way, where is that frame), and backtracks by snapshot and
restore, so the design favours cheap state changes:

- The robot is its URDF with a fixed base; a planar base moves through its three
  virtual joints, so :meth:`World.set_positions` is one ``resetJointStatesMultiDof``
  call for base and arm alike. Held objects follow the tip in the same call.
- Each object is one multi-shape body; an articulated object has one body per static
  model, created once and swapped by :meth:`World.set_model` (see objects.py).
- Collision roles and allowed pairs live in Bullet's broad phase (see filters.py), so
  the checker (collision.py) reads only contacts that count.
- A :class:`Snapshot` is plain immutable data (joint values, object poses, models,
  anchors, attachments); :meth:`World.restore` touches only what differs.

Several worlds in one process are independent: every call passes ``physicsClientId``.
A world is a context manager and closes its client on exit (or when collected).

API (the motion layer codes against it; names are manifest names, poses are
``(position, quaternion xyzw)`` numpy pairs, everything in the world frame)::

    with World.from_problem(load_problem("problems/spot_erase_board.yaml")) as w:
        w.client, w.robot, w.robot_name, w.problem
        w.groups(); w.group_joints("arm"); w.group_joints("base")  # planar: x, y, yaw
        w.joint_limits(joints); w.velocity_limits(joints)    # yaw in [-pi, pi]
        w.get_positions(joints); w.set_positions(joints, q)  # held objects follow
        w.tip_link("arm"); w.link_pose("gripper_tip"); w.hand_links("arm")
        w.named_configuration("stow"); w.start_configuration(); w.movable_joints()
        w.object_names(); w.body_of("d1"); w.name_of(body); w.link_name(body, link)
        w.object_pose("e1"); w.set_object_pose("e1", pos, quat)
        w.frames("c1"); w.frame_pose("c1", "drawer"); w.frame_local("e1", "face")
        w.pose_in("b1", xyz, rpy, frame=None)
        w.models("d1"); w.model_of("d1"); w.set_model("d1", "open")
        w.attach("e1", "arm", grasp=None); w.detach("e1"); w.attached(); w.grasp_of("e1")
        w.aabb("d1", model=None); w.movable_or_articulated()
        s = w.snapshot(); w.restore(s)
        w.checker  # collision.py: is_valid, validity_fn, contacts, blame, allowed, ...
"""

from __future__ import annotations

import contextlib
import weakref
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.world import acm
from tasp_cli.world._pb import p, quiet
from tasp_cli.world.filters import ROLE_HELD, ROLE_ROBOT, ROLE_WORLD, PairFilter, set_role
from tasp_cli.world.geometry import BodyBuilder
from tasp_cli.world.objects import Objects
from tasp_cli.world.robot import RobotBody, load_robot, named_configuration, start_configuration
from tasp_cli.world.snapshot import Attachment, ObjectState, Snapshot, restore, take
from tasp_cli.world.transforms import Array, PoseT, as_pose, compose, invert, pose_from

if TYPE_CHECKING:
    from tasp_cli.manifest.load import LoadedProblem
    from tasp_cli.world.collision import CollisionChecker


class World:
    """One problem's PyBullet world. Build with :meth:`from_problem`."""

    def __init__(self, lp: LoadedProblem) -> None:
        with quiet():
            self.client: int = p.connect(p.DIRECT)
        self._finalizer = weakref.finalize(self, _disconnect, self.client)
        try:
            self._build(lp)
        except BaseException:
            self.close()
            raise

    def _build(self, lp: LoadedProblem) -> None:
        self.problem = lp
        spec = lp.manifest.model.robot
        self._rb: RobotBody = load_robot(self.client, lp.manifest.resolve(spec.urdf), spec)
        self.robot: int = self._rb.body
        self.robot_name: str = spec.name
        self.pairs = PairFilter(self.client)
        for link in self._rb.geometric:
            p.setCollisionFilterGroupMask(self.robot, link, *ROLE_ROBOT,
                                          physicsClientId=self.client)
        self._objects = Objects(self.client, BodyBuilder(self.client, lp.resolve),
                                lp.model.objects, spec.padding)
        self._attached: dict[str, tuple[Attachment, list[Any]]] = {}
        #: (body, tip link, grasp pos, grasp quat) per held object: the hot path's view.
        self._att_fast: list[tuple[int, int, tuple[float, ...], tuple[float, ...]]] = []
        self._index_cache: dict[tuple[str, ...], list[int]] = {}
        self._place_robot(lp)
        self.pairs.allow(acm.permanent_pairs(self, self._start))
        for obj, held in lp.model.robot.holding.items():
            g = held.grasp
            self.attach(obj, held.group, pose_from(g.xyz, g.rpy, g.quat))
        from tasp_cli.world.collision import CollisionChecker

        self.checker: CollisionChecker = CollisionChecker(self)

    @classmethod
    def from_problem(cls, lp: LoadedProblem) -> World:
        return cls(lp)

    def _place_robot(self, lp: LoadedProblem) -> None:
        start = lp.model.robot
        if start.pose is not None and not self._rb.planar:
            pose = pose_from(start.pose.xyz, start.pose.rpy, start.pose.quat)
            if start.pose.relative_to != "world":
                ref = self._objects.get(start.pose.relative_to)
                pose = compose((ref.pos, ref.quat), pose)
            # PyBullet places a base by its centre of mass, not by its URDF frame
            com = compose(pose, self._rb.base_inertial)
            p.resetBasePositionAndOrientation(self.robot, com[0].tolist(), com[1].tolist(),
                                              physicsClientId=self.client)
        self._start = start_configuration(self._rb.spec, start)
        self.set_positions(list(self._start), list(self._start.values()))

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        self._finalizer()

    @property
    def closed(self) -> bool:
        return not self._finalizer.alive

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ joints
    def groups(self) -> list[str]:
        return list(self._rb.spec.groups) + (["base"] if self._rb.planar else [])

    def group_joints(self, group: str) -> list[str]:
        """A manifest group's joints; ``base`` is the planar base's (x, y, yaw)."""
        if group == "base" and self._rb.base_joints:
            return list(self._rb.base_joints)
        return list(self._rb.group(group).joints)

    def tip_link(self, group: str) -> str:
        tip = self._rb.group(group).tip
        if tip is None:
            raise ValueError(f"group '{group}' has no tip link")
        return tip

    def gripper_joints(self, group: str) -> list[str]:
        g = self._rb.group(group).gripper
        return list(g.joints) if g else []

    def movable_joints(self) -> list[str]:
        return self._rb.movable_names

    def named_configuration(self, name: str) -> dict[str, float]:
        return named_configuration(self._rb.spec, name)

    def start_configuration(self) -> dict[str, float]:
        return dict(self._start)

    def _indices(self, joints: Sequence[str]) -> list[int]:
        key = tuple(joints)
        idx = self._index_cache.get(key)
        if idx is None:
            try:
                idx = [self._rb.joint_index[j] for j in key]
            except KeyError as exc:
                raise KeyError(f"robot '{self.robot_name}' has no joint {exc}") from None
            self._index_cache[key] = idx
        return idx

    def joint_limits(self, joints: Sequence[str]) -> tuple[Array, Array]:
        self._indices(joints)
        return (np.array([self._rb.lower[j] for j in joints]),
                np.array([self._rb.upper[j] for j in joints]))

    def velocity_limits(self, joints: Sequence[str]) -> Array:
        self._indices(joints)
        return np.array([self._rb.velocity[j] for j in joints])

    def acceleration_limits(self, joints: Sequence[str]) -> Array:
        """The manifest's acceleration limits (URDFs have none)."""
        self._indices(joints)
        spec = self.problem.manifest.model.robot
        return np.array([spec.acceleration_of(j) for j in joints])

    def get_positions(self, joints: Sequence[str]) -> Array:
        states = p.getJointStates(self.robot, self._indices(joints), physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def set_positions(self, joints: Sequence[str], values: ArrayLike) -> None:
        """Reset joints (no dynamics); held objects follow the tip."""
        idx = self._indices(joints)
        vals = np.asarray(values, dtype=float).reshape(-1, 1).tolist()
        if len(vals) != len(idx):
            raise ValueError(f"{len(idx)} joints but {len(vals)} values")
        p.resetJointStatesMultiDof(self.robot, idx, vals, physicsClientId=self.client)
        if self._att_fast:
            self._follow()

    def _follow(self) -> None:
        cid, robot = self.client, self.robot
        for body, tip, gp, gq in self._att_fast:
            ls = p.getLinkState(robot, tip, computeForwardKinematics=1, physicsClientId=cid)
            pos, orn = p.multiplyTransforms(ls[4], ls[5], gp, gq)
            p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=cid)

    def link_pose(self, link: str) -> PoseT:
        """A robot link's frame (URDF frame, not its centre of mass) in the world."""
        i = self._rb.link(link)
        if i == -1:  # the base's pose is its centre of mass: take the inertial offset off
            com = p.getBasePositionAndOrientation(self.robot, physicsClientId=self.client)
            return compose(as_pose(*com), invert(self._rb.base_inertial))
        s = p.getLinkState(self.robot, i, computeForwardKinematics=1, physicsClientId=self.client)
        return np.array(s[4]), np.array(s[5])

    # ------------------------------------------------------------------ objects
    def object_names(self) -> list[str]:
        return list(self._objects.by_name)

    def movable_or_articulated(self) -> list[str]:
        return [n for n, o in self._objects.by_name.items() if o.candidate]

    def is_movable(self, name: str) -> bool:
        return bool(self._objects.get(name).spec.movable)

    def body_of(self, name: str) -> int:
        return self.robot if name == self.robot_name else self._objects.get(name).body

    def name_of(self, body: int) -> str:
        if body == self.robot:
            return self.robot_name
        try:
            return self._objects.by_body[body].name
        except KeyError:
            raise KeyError(f"no body {body} in this world") from None

    def link_name(self, body: int, link: int) -> str:
        """A contact's link as a name: a URDF link, or ``[model.]shapeN`` of an object."""
        if body == self.robot:
            return self._rb.link_name[link]
        return self._objects.by_body[body].link_label(link)

    def object_pose(self, name: str) -> PoseT:
        obj = self._objects.get(name)
        if obj.held:
            self._objects.sync_pose(obj)
        return obj.pos.copy(), obj.quat.copy()

    def set_object_pose(self, name: str, pos: ArrayLike, quat: ArrayLike) -> None:
        """Place a free object (it loses its anchor; objects anchored to it follow)."""
        obj = self._objects.get(name)
        if obj.held:
            raise ValueError(f"'{name}' is held by group '{self._attached[name][0].group}': "
                             "detach it first")
        obj.anchor = None
        self._objects.place(obj, *as_pose(pos, quat))
        self._objects.repose_dependents(obj)

    def frames(self, name: str) -> list[str]:
        return list(self._objects.get(name).frames())

    def frame_pose(self, name: str, frame: str) -> PoseT:
        """A named frame of an object (its current static model's frames first)."""
        obj = self._objects.get(name)
        if obj.held:
            self._objects.sync_pose(obj)
        return self._objects.frame_pose(obj, frame)

    def frame_local(self, name: str, frame: str) -> PoseT:
        """A named frame of an object in the object's own frame (current static model)."""
        return self._objects.frame_local(self._objects.get(name), frame)

    def pose_in(self, name: str, xyz: ArrayLike = (0.0, 0.0, 0.0),
                rpy: ArrayLike = (0.0, 0.0, 0.0), frame: str | None = None) -> PoseT:
        """A pose given relative to an object (or one of its frames) in the world."""
        ref = self.frame_pose(name, frame) if frame else self.object_pose(name)
        return compose(ref, pose_from(np.asarray(xyz, dtype=float).tolist(),
                                      np.asarray(rpy, dtype=float).tolist()))

    def models(self, name: str) -> list[str]:
        return list(self._objects.get(name).spec.models or [])

    def model_of(self, name: str) -> str | None:
        obj = self._objects.get(name)
        return obj.model if obj.articulated else None

    def set_model(self, name: str, state: str) -> None:
        """Switch an articulated object's static model; objects resting in its frames
        move with it."""
        obj = self._objects.get(name)
        before = obj.body
        self._objects.switch(obj, state)
        if obj.held and obj.body != before:
            self._refresh_fast()
        self._objects.repose_dependents(obj)

    def aabb(self, name: str, model: str | None = None) -> tuple[Array, Array]:
        """World AABB of an object (current or another static model), or of the robot."""
        if name == self.robot_name:
            boxes = [p.getAABB(self.robot, k, physicsClientId=self.client)
                     for k in self._rb.geometric]
            return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
        return self._objects.aabb(self._objects.get(name), model)

    def robot_link_aabbs(self) -> list[tuple[Array, Array]]:
        return [tuple(map(np.array, p.getAABB(self.robot, k, physicsClientId=self.client)))
                for k in self._rb.geometric]  # type: ignore[misc]

    # ------------------------------------------------------------------ grasping
    def attach(self, obj: str, group: str, grasp: tuple[ArrayLike, ArrayLike] | None = None,
               ) -> None:
        """Attach ``obj`` rigidly to ``group``'s tip. ``grasp`` is the object's pose in
        the tip frame (the inverse of a manifest GraspPose, which is the tip pose in the
        object frame); None keeps the current relative pose. The object may then touch
        the hand (the links fixed to the tip and the fingers)."""
        o = self._objects.get(obj)
        if o.held:
            raise ValueError(f"'{obj}' is already held by group "
                             f"'{self._attached[obj][0].group}'")
        if not o.spec.movable:
            raise ValueError(f"'{obj}' is not movable and cannot be attached")
        if grasp is None:
            gpose = compose(invert(self.link_pose(self.tip_link(group))), (o.pos, o.quat))
        else:
            gpose = as_pose(*grasp)
        hand = [(self.robot, self._rb.link(n)) for n in self.hand_links(group)]
        keys = self.pairs.allow([(x, h) for x in acm.link_keys(self, obj) for h in hand])
        att = Attachment(obj, group, tuple(gpose[0].tolist()), tuple(gpose[1].tolist()))
        self._attached[obj] = (att, keys)
        o.held, o.anchor = True, None
        set_role(self.client, o.body, o.geometry.n_shapes, ROLE_HELD)
        self._refresh_fast()
        self._follow()

    def detach(self, obj: str) -> None:
        """Release a held object where it is now."""
        o = self._objects.get(obj)
        if not o.held:
            raise ValueError(f"'{obj}' is not held")
        self._objects.sync_pose(o)
        _, keys = self._attached.pop(obj)
        self.pairs.release(keys)
        o.held = False
        set_role(self.client, o.body, o.geometry.n_shapes, ROLE_WORLD)
        self._refresh_fast()
        self._objects.repose_dependents(o)

    def hand_links(self, group: str) -> list[str]:
        """Links a held object may touch: the rigid hand the tip is fixed to and the
        fingers (links with geometry only)."""
        geo = set(self._rb.geometric)
        return [self._rb.link_name[k] for k in sorted(self._rb.gripper_links(group)) if k in geo]

    def attached(self) -> dict[str, str]:
        return {name: att.group for name, (att, _) in self._attached.items()}

    def grasp_of(self, obj: str) -> PoseT:
        att = self._attached[obj][0]
        return as_pose(att.grasp_pos, att.grasp_quat)

    def _refresh_fast(self) -> None:
        self._att_fast[:] = [
            (self._objects.by_name[n].body, self._rb.link(self.tip_link(a.group)),
             a.grasp_pos, a.grasp_quat) for n, (a, _) in self._attached.items()]

    def held_bodies(self) -> list[int]:
        return [entry[0] for entry in self._att_fast]

    # ------------------------------------------------------------------ snapshots
    def snapshot(self) -> Snapshot:
        """The whole geometric state, as immutable plain data (snapshot.py)."""
        return take(self)

    def restore(self, s: Snapshot) -> None:
        """Return to a snapshot, touching only what differs."""
        restore(self, s)


def _disconnect(cid: int) -> None:
    with contextlib.suppress(Exception):  # interpreter shutting down, client gone
        p.disconnect(physicsClientId=cid)


__all__ = ["Attachment", "ObjectState", "Snapshot", "World"]
