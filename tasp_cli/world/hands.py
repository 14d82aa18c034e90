"""Hands of the physics world: grasps as fixed constraints, handles, pinned objects.

Why constraints made where the fingers stopped: a grasp in simulation should be as
good or as poor as the closing gripper left it, so the in-hand pose is whatever the
physics produced, and the tool frame of a skewed eraser is skewed. Mixed into
:class:`~tasp_cli.world.physics.PhysicsWorld`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from tasp_cli.world._pb import p
from tasp_cli.world.dynamic import fixed_constraint
from tasp_cli.world.sim_objects import GRASP_FORCE, SimObject
from tasp_cli.world.transforms import PoseT, compose, invert


@dataclass
class Hold:
    obj: str
    group: str
    tip: int                               # robot link index
    local: PoseT                           # object pose in the tip link frame
    constraint: int


class HandsMixin:
    """Grasping of a PhysicsWorld (see the module docstring)."""

    client: int
    robot: int
    rb: Any
    objects: dict[str, SimObject]
    holds: dict[str, Hold]
    grips: dict[str, tuple[int, int]]

    if TYPE_CHECKING:  # provided by PhysicsWorld and ObjectsMixin
        def body_of(self, name: str) -> int: ...
        def object_pose(self, name: str) -> PoseT: ...
        def tip_link(self, group: str) -> str: ...
        def hand_link_indices(self, group: str) -> list[int]: ...
        def link_frame(self, link: int) -> PoseT: ...
        def _place(self, o: SimObject, pose: PoseT) -> None: ...
    def attach(self, name: str, group: str) -> None:
        """Weld ``name`` to the group's tip where it is now."""
        if name in self.holds:
            raise ValueError(f"'{name}' is already held by '{self.holds[name].group}'")
        body = self.body_of(name)
        tip = self.rb.link(self.tip_link(group))
        local = compose(invert(self.link_frame(tip)), self.object_pose(name))
        c = fixed_constraint(self.client, self.robot, tip, body, -1, GRASP_FORCE)
        self.holds[name] = Hold(name, group, tip, local, c)
        if name in self.objects:
            o = self.objects[name]
            o.mode, o.anchor = "held", None
        for link in self.hand_link_indices(group):
            for k in range(-1, p.getNumJoints(body, physicsClientId=self.client)):
                p.setCollisionFilterPair(self.robot, body, link, k, 0, physicsClientId=self.client)

    def detach(self, name: str) -> None:
        """Let go: the object is free and falls where physics takes it."""
        h = self.holds.pop(name)
        p.removeConstraint(h.constraint, physicsClientId=self.client)
        body = self.body_of(name)
        for link in self.hand_link_indices(h.group):
            for k in range(-1, p.getNumJoints(body, physicsClientId=self.client)):
                p.setCollisionFilterPair(self.robot, body, link, k, 1, physicsClientId=self.client)
        if name in self.objects:
            self.objects[name].mode = "free"

    def grip(self, group: str, name: str, reach: float) -> bool:
        """Weld the tip to the nearest link of ``name`` within ``reach`` (a handle)."""
        body = self.body_of(name)
        hand = self.hand_link_indices(group)
        near = [c for link in hand for c in p.getClosestPoints(
            self.robot, body, reach, linkIndexA=link, physicsClientId=self.client)]
        if not near:
            return False
        link = min(near, key=lambda c: c[8])[4]
        tip = self.rb.link(self.tip_link(group))
        c = fixed_constraint(self.client, self.robot, tip, body, link, GRASP_FORCE)
        self.grips[group] = (c, body)
        for h in hand:
            for k in range(-1, p.getNumJoints(body, physicsClientId=self.client)):
                p.setCollisionFilterPair(self.robot, body, h, k, 0, physicsClientId=self.client)
        return True

    def ungrip(self, group: str) -> None:
        c, body = self.grips.pop(group)
        p.removeConstraint(c, physicsClientId=self.client)
        for h in self.hand_link_indices(group):
            for k in range(-1, p.getNumJoints(body, physicsClientId=self.client)):
                p.setCollisionFilterPair(self.robot, body, h, k, 1, physicsClientId=self.client)

    def held(self) -> dict[str, str]:
        return {n: h.group for n, h in self.holds.items()}

    def grasp_local(self, name: str) -> PoseT:
        """The held object's pose in the tip frame, as the physics has it now."""
        h = self.holds[name]
        return compose(invert(self.link_frame(h.tip)), self.object_pose(name))

    def free(self, name: str) -> None:
        o = self.objects[name]
        if o.mode == "pinned":
            o.mode, o.anchor = "free", None

    def pin(self, name: str) -> None:
        o = self.objects[name]
        if o.mode == "free":
            o.pose = self.object_pose(name)
            o.mode = "pinned"
            self._place(o, o.pose)
