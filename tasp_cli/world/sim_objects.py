"""Objects of the physics world: poses, anchors, named frames, static models, parts.

Why apart from physics.py: this is bookkeeping over bodies (where an object is, what it
rests in, which static model is current, where a frame of a turning door is now), with
a few PyBullet calls; the world's build and its stepping live in physics.py. Mixed
into :class:`~tasp_cli.world.physics.PhysicsWorld`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tasp_cli.world._pb import p
from tasp_cli.world.dynamic import fixed_constraint
from tasp_cli.world.transforms import PoseT, as_pose, compose, invert, pose_from

#: A grasp constraint's strength, N: far above what any skill here pulls with.
GRASP_FORCE = 2000.0
PARK_Z = -1000.0


@dataclass
class SimObject:
    """One problem object in the physics world."""

    name: str
    spec: Any                              # tasp_cli.manifest.problem.WorldObject
    body: int
    model: str = ""                        # current static model ('' if none)
    mode: str = "static"                   # static | pinned | free | held | articulated
    pose: PoseT = field(default_factory=lambda: as_pose((0, 0, 0)))
    anchor: tuple[str, str | None, PoseT] | None = None   # (parent, frame, local pose)
    joint: int = -1                        # sim-model joint index
    link: int = -1                         # the link that joint moves
    static_bodies: dict[str, int] = field(default_factory=dict)

    @property
    def sim_model(self) -> Any:
        return self.spec.sim_model

    @property
    def dynamic(self) -> bool:
        return self.mode in ("pinned", "free", "held")



class ObjectsMixin:
    """Object bookkeeping of a PhysicsWorld (see the module docstring)."""

    client: int
    objects: dict[str, SimObject]
    parts: dict[str, int]
    holds: dict[str, Any]
    robot: int
    builder: Any
    _park: int

    def _park_body(self, body: int) -> None:
        self._park += 1
        p.resetBasePositionAndOrientation(body, [0.0, 10.0 * self._park, PARK_Z], [0, 0, 0, 1],
                                          physicsClientId=self.client)
    def body_of(self, name: str) -> int:
        if name in self.parts:
            return self.parts[name]
        return self.objects[name].body

    def object_pose(self, name: str) -> PoseT:
        if name in self.parts:
            return as_pose(*p.getBasePositionAndOrientation(self.parts[name],
                                                            physicsClientId=self.client))
        o = self.objects[name]
        if o.mode in ("free", "held"):
            o.pose = as_pose(*p.getBasePositionAndOrientation(o.body,
                                                              physicsClientId=self.client))
        return o.pose[0].copy(), o.pose[1].copy()

    def set_object_pose(self, name: str, pose: PoseT) -> None:
        """Move an object that nothing holds (perturbation); dependents follow. An object
        resting in another's frame (an eraser in a drawer) stays anchored there, at its
        new place, so it still rides out with the drawer."""
        o = self.objects[name]
        if o.mode == "held":
            raise ValueError(f"'{name}' is held")
        if o.anchor is not None:
            parent, frame, _ = o.anchor
            ref = self.frame_pose(parent, frame) if frame else self.object_pose(parent)
            o.anchor = (parent, frame, compose(invert(ref), as_pose(*pose)))
        if o.mode == "articulated":
            com = compose(pose, as_pose(*p.getDynamicsInfo(o.body, -1,
                                                           physicsClientId=self.client)[3:5]))
            p.resetBasePositionAndOrientation(o.body, com[0].tolist(), com[1].tolist(),
                                              physicsClientId=self.client)
            o.pose = as_pose(*pose)
        else:
            self._place(o, pose)
        self._repose_dependents(name)

    def _place(self, o: SimObject, pose: PoseT) -> None:
        o.pose = as_pose(*pose)
        p.resetBasePositionAndOrientation(o.body, o.pose[0].tolist(), o.pose[1].tolist(),
                                          physicsClientId=self.client)
        if o.dynamic:
            p.resetBaseVelocity(o.body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)

    def _anchored(self, anchor: tuple[str, str | None, PoseT]) -> PoseT:
        parent, frame, local = anchor
        ref = self.frame_pose(parent, frame) if frame else self.object_pose(parent)
        return compose(ref, local)

    def _repose_dependents(self, parent: str) -> None:
        for o in self.objects.values():
            if o.anchor is None or o.anchor[0] != parent or o.mode != "pinned":
                continue
            frame = o.anchor[1]
            if frame is not None and frame not in self.frames(parent):
                continue
            self._place(o, self._anchored(o.anchor))
            self._repose_dependents(o.name)

    def frames(self, name: str) -> dict[str, Any]:
        o = self.objects[name]
        out = dict(o.spec.frames)
        if o.spec.models is not None:
            out.update(o.spec.models[self.model_of(name)].frames)
        return out

    def frame_pose(self, name: str, frame: str) -> PoseT:
        """A named frame of an object. On a sim model the frame of the nearest static
        model is carried by the moving link from that model's joint value to now."""
        o = self.objects[name]
        frames = self.frames(name)
        if frame not in frames:
            raise KeyError(f"object '{name}' has no frame '{frame}'")
        f = frames[frame]
        nominal = compose(self.object_pose(name), pose_from(f.xyz, f.rpy))
        if o.mode != "articulated":
            return nominal
        model = self.model_of(name)
        theta_m = float(o.sim_model.states[model])
        theta, _ = self.joint_state(name)
        now = self._link_at(o, theta)
        then = self._link_at(o, theta_m)
        return compose(compose(now, invert(then)), nominal)

    def _link_at(self, o: SimObject, theta: float) -> PoseT:
        cur, vel = self.joint_state(o.name)
        p.resetJointState(o.body, o.joint, theta, 0.0, physicsClientId=self.client)
        s = p.getLinkState(o.body, o.link, computeForwardKinematics=1,
                           physicsClientId=self.client)
        p.resetJointState(o.body, o.joint, cur, vel, physicsClientId=self.client)
        return np.array(s[4]), np.array(s[5])

    def joint_state(self, name: str) -> tuple[float, float]:
        o = self.objects[name]
        s = p.getJointState(o.body, o.joint, physicsClientId=self.client)
        return float(s[0]), float(s[1])

    def model_of(self, name: str) -> str:
        """The current static model; for a sim model, the state nearest its joint."""
        o = self.objects[name]
        if o.mode != "articulated":
            return o.model
        theta, _ = self.joint_state(name)
        states = o.sim_model.states
        return min(states, key=lambda s: abs(float(states[s]) - theta))

    def set_model(self, name: str, state: str) -> None:
        """Switch a static model (an object without a sim model); pinned dependents and
        a holding constraint follow."""
        o = self.objects[name]
        if o.mode == "articulated":
            raise ValueError(f"'{name}' moves by its sim model's joint, not by switching")
        if o.spec.models is None or state not in o.spec.models:
            raise KeyError(f"object '{name}' has no static model '{state}'")
        if state == o.model:
            return
        pose = self.object_pose(name)
        if o.static_bodies:
            self._park_body(o.body)
            o.body = o.static_bodies[state]
            o.model = state
            self._place(o, pose)
        else:
            hold = self.holds.get(name)
            if hold is not None:
                p.removeConstraint(hold.constraint, physicsClientId=self.client)
            p.removeBody(o.body, physicsClientId=self.client)
            o.body = self.builder.build_dynamic(o.spec.models[state].shapes, o.spec.mass, pose)
            o.model = state
            if hold is not None:
                hold.constraint = fixed_constraint(self.client, self.robot, hold.tip, o.body,
                                                   -1, GRASP_FORCE)
        self._repose_dependents(name)

    def add_part(self, name: str, shapes: Sequence[Any], mass: float, pose: PoseT) -> int:
        """A released part (a lid) as a free dynamic body."""
        body = self.builder.build_dynamic(shapes, mass, pose)
        self.parts[name] = body
        return body
