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

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.world import acm
from tasp_cli.world._pb import p
from tasp_cli.world.core import RobotCore
from tasp_cli.world.filters import ROLE_HELD, ROLE_ROBOT, ROLE_WORLD, PairFilter, set_role
from tasp_cli.world.geometry import BodyBuilder
from tasp_cli.world.objects import Objects
from tasp_cli.world.robot import load_robot, start_configuration
from tasp_cli.world.snapshot import Attachment, ObjectState, Snapshot, restore, take
from tasp_cli.world.transforms import Array, PoseT, as_pose, compose, invert, pose_from

if TYPE_CHECKING:
    from tasp_cli.manifest.load import LoadedProblem
    from tasp_cli.world.collision import CollisionChecker


class SceneEventLike(Protocol):
    """What :meth:`World.apply_event` reads of a scene event (world/ does not import
    the bundle's models)."""

    kind: str
    object: str
    group: str | None
    state: str | None
    pose_xyz: Sequence[float] | None
    pose_quat: Sequence[float] | None


class World(RobotCore):
    """One problem's PyBullet world. Build with :meth:`from_problem`."""

    def _build(self, lp: LoadedProblem) -> None:
        self.problem = lp
        spec = lp.manifest.model.robot
        self.rb = load_robot(self.client, lp.manifest.resolve(spec.urdf), spec)
        self.robot: int = self.rb.body
        self.robot_name: str = spec.name
        self.pairs = PairFilter(self.client)
        for link in self.rb.geometric:
            p.setCollisionFilterGroupMask(self.robot, link, *ROLE_ROBOT,
                                          physicsClientId=self.client)
        #: the objects' bodies, models and anchors (objects.py)
        self.scene = Objects(self.client, BodyBuilder(self.client, lp.resolve),
                             lp.model.objects, spec.padding)
        self._attached: dict[str, tuple[Attachment, list[Any]]] = {}
        #: (body, tip link, grasp pos, grasp quat) per held object: the hot path's view.
        self._att_fast: list[tuple[int, int, tuple[float, ...], tuple[float, ...]]] = []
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
        if start.pose is not None and not self.rb.planar:
            pose = pose_from(start.pose.xyz, start.pose.rpy, start.pose.quat)
            if start.pose.relative_to != "world":
                ref = self.scene.get(start.pose.relative_to)
                pose = compose((ref.pos, ref.quat), pose)
            self.place_base(pose)
        self._start = start_configuration(self.rb.spec, start)
        self.set_positions(list(self._start), list(self._start.values()))

    def __enter__(self) -> World:
        return self

    # ------------------------------------------------------------------ joints
    def start_configuration(self) -> dict[str, float]:
        return dict(self._start)

    def _moved(self) -> None:
        if self._att_fast:
            self._follow()

    def _follow(self) -> None:
        cid, robot = self.client, self.robot
        for body, tip, gp, gq in self._att_fast:
            ls = p.getLinkState(robot, tip, computeForwardKinematics=1, physicsClientId=cid)
            pos, orn = p.multiplyTransforms(ls[4], ls[5], gp, gq)
            p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=cid)

    # ------------------------------------------------------------------ objects
    def object_names(self) -> list[str]:
        return list(self.scene.by_name)

    def movable_or_articulated(self) -> list[str]:
        return [n for n, o in self.scene.by_name.items() if o.candidate]

    def is_movable(self, name: str) -> bool:
        return bool(self.scene.get(name).spec.movable)

    def body_of(self, name: str) -> int:
        return self.robot if name == self.robot_name else self.scene.get(name).body

    def name_of(self, body: int) -> str:
        if body == self.robot:
            return self.robot_name
        try:
            return self.scene.by_body[body].name
        except KeyError:
            raise KeyError(f"no body {body} in this world") from None

    def link_name(self, body: int, link: int) -> str:
        """A contact's link as a name: a URDF link, or ``[model.]shapeN`` of an object."""
        if body == self.robot:
            return self.rb.link_name[link]
        return self.scene.by_body[body].link_label(link)

    def object_pose(self, name: str) -> PoseT:
        obj = self.scene.get(name)
        if obj.held:
            self.scene.sync_pose(obj)
        return obj.pos.copy(), obj.quat.copy()

    def set_object_pose(self, name: str, pos: ArrayLike, quat: ArrayLike) -> None:
        """Place a free object (it loses its anchor; objects anchored to it follow)."""
        obj = self.scene.get(name)
        if obj.held:
            raise ValueError(f"'{name}' is held by group '{self._attached[name][0].group}': "
                             "detach it first")
        obj.anchor = None
        self.scene.place(obj, *as_pose(pos, quat))
        self.scene.repose_dependents(obj)

    def frames(self, name: str) -> list[str]:
        return list(self.scene.get(name).frames())

    def frame_pose(self, name: str, frame: str) -> PoseT:
        """A named frame of an object (its current static model's frames first)."""
        obj = self.scene.get(name)
        if obj.held:
            self.scene.sync_pose(obj)
        return self.scene.frame_pose(obj, frame)

    def frame_local(self, name: str, frame: str) -> PoseT:
        """A named frame of an object in the object's own frame (current static model)."""
        return self.scene.frame_local(self.scene.get(name), frame)

    def pose_in(self, name: str, xyz: ArrayLike = (0.0, 0.0, 0.0),
                rpy: ArrayLike = (0.0, 0.0, 0.0), frame: str | None = None) -> PoseT:
        """A pose given relative to an object (or one of its frames) in the world."""
        ref = self.frame_pose(name, frame) if frame else self.object_pose(name)
        return compose(ref, pose_from(np.asarray(xyz, dtype=float).tolist(),
                                      np.asarray(rpy, dtype=float).tolist()))

    def models(self, name: str) -> list[str]:
        return list(self.scene.get(name).spec.models or [])

    def model_of(self, name: str) -> str | None:
        obj = self.scene.get(name)
        return obj.model if obj.articulated else None

    def set_model(self, name: str, state: str) -> None:
        """Switch an articulated object's static model; objects resting in its frames
        move with it."""
        obj = self.scene.get(name)
        before = obj.body
        self.scene.switch(obj, state)
        if obj.held and obj.body != before:
            self._refresh_fast()
        self.scene.repose_dependents(obj)

    def aabb(self, name: str, model: str | None = None) -> tuple[Array, Array]:
        """World AABB of an object (current or another static model), or of the robot."""
        if name == self.robot_name:
            boxes = [p.getAABB(self.robot, k, physicsClientId=self.client)
                     for k in self.rb.geometric]
            return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
        return self.scene.aabb(self.scene.get(name), model)

    def local_box(self, name: str) -> tuple[Array, Array]:
        """An object's box in its own frame (current static model, padding included):
        its extent at any orientation, where a world AABB grows with the turn."""
        geo = self.scene.get(name).geometry
        return geo.local_lo.copy(), geo.local_hi.copy()

    def supports(self, names: frozenset[str], gap: float = 0.005) -> frozenset[str]:
        """Fixed objects touching (within ``gap``) one of ``names`` that nothing holds:
        what they are mounted on or stand on (the wall behind a board, the table under a
        plate), which what the robot holds may graze while it works on them."""
        held = set(self.attached())
        candidates = set(self.movable_or_articulated())
        return frozenset(o for n in names if n not in held and n in self.object_names()
                         for o in self.touching(n, gap)
                         if o not in names and o not in held and o not in candidates)

    def touching(self, name: str, gap: float = 0.003) -> list[str]:
        """Objects within ``gap`` of ``name`` (what it rests on, what rests on it, what
        leans on it), in the problem's object order."""
        body = self.body_of(name)
        return [o for o in self.object_names() if o != name and p.getClosestPoints(
            body, self.body_of(o), gap, physicsClientId=self.client)]

    def robot_link_aabbs(self) -> list[tuple[Array, Array]]:
        return [tuple(map(np.array, p.getAABB(self.robot, k, physicsClientId=self.client)))
                for k in self.rb.geometric]  # type: ignore[misc]

    # ------------------------------------------------------------------ grasping
    def attach(self, obj: str, group: str, grasp: tuple[ArrayLike, ArrayLike] | None = None,
               ) -> None:
        """Attach ``obj`` rigidly to ``group``'s tip. ``grasp`` is the object's pose in
        the tip frame (the inverse of a manifest GraspPose, which is the tip pose in the
        object frame); None keeps the current relative pose. The object may then touch
        the hand (the links fixed to the tip and the fingers)."""
        o = self.scene.get(obj)
        if o.held:
            raise ValueError(f"'{obj}' is already held by group "
                             f"'{self._attached[obj][0].group}'")
        if not o.spec.movable:
            raise ValueError(f"'{obj}' is not movable and cannot be attached")
        if grasp is None:
            gpose = compose(invert(self.link_pose(self.tip_link(group))), (o.pos, o.quat))
        else:
            gpose = as_pose(*grasp)
        hand = [(self.robot, self.rb.link(n)) for n in self.hand_links(group)]
        keys = self.pairs.allow([(x, h) for x in acm.link_keys(self, obj) for h in hand])
        att = Attachment(obj, group, tuple(gpose[0].tolist()), tuple(gpose[1].tolist()))
        self._attached[obj] = (att, keys)
        o.held, o.anchor = True, None
        set_role(self.client, o.body, o.geometry.n_shapes, ROLE_HELD)
        self._refresh_fast()
        self._follow()

    def detach(self, obj: str) -> None:
        """Release a held object where it is now."""
        o = self.scene.get(obj)
        if not o.held:
            raise ValueError(f"'{obj}' is not held")
        self.scene.sync_pose(o)
        _, keys = self._attached.pop(obj)
        self.pairs.release(keys)
        o.held = False
        set_role(self.client, o.body, o.geometry.n_shapes, ROLE_WORLD)
        self._refresh_fast()
        self.scene.repose_dependents(o)

    def attached(self) -> dict[str, str]:
        return {name: att.group for name, (att, _) in self._attached.items()}

    def grasp_of(self, obj: str) -> PoseT:
        att = self._attached[obj][0]
        return as_pose(att.grasp_pos, att.grasp_quat)

    def _refresh_fast(self) -> None:
        self._att_fast[:] = [
            (self.scene.by_name[n].body, self.rb.link(self.tip_link(a.group)),
             a.grasp_pos, a.grasp_quat) for n, (a, _) in self._attached.items()]

    def held_bodies(self) -> list[int]:
        return [entry[0] for entry in self._att_fast]

    # ------------------------------------------------------------------ scene events
    def apply_event(self, ev: SceneEventLike) -> None:
        """A plan's scene event (bundle/format.py ``SceneEvent``) applied to this world:
        a model switched, an object attached or detached (and put where the plan left
        it). An attach of what is already held is a no-op; ``release`` and ``move`` have
        no effect here (a released part has no body in the planning world)."""
        if ev.kind == "model" and ev.state:
            self.set_model(ev.object, ev.state)
        elif ev.kind == "attach" and ev.group:
            if ev.object not in self._attached:
                self.attach(ev.object, ev.group)
        elif ev.kind == "detach":
            if ev.object in self._attached:
                self.detach(ev.object)
            if ev.pose_xyz and ev.pose_quat:
                self.set_object_pose(ev.object, ev.pose_xyz, ev.pose_quat)

    # ------------------------------------------------------------------ snapshots
    def snapshot(self) -> Snapshot:
        """The whole geometric state, as immutable plain data (snapshot.py)."""
        return take(self)

    def restore(self, s: Snapshot) -> None:
        """Return to a snapshot, touching only what differs."""
        restore(self, s)


__all__ = ["Attachment", "ObjectState", "Snapshot", "World"]
