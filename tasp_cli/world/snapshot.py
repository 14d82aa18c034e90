"""Snapshots of a world's geometric state, and restoring them.

Why plain frozen data: refinement backtracks constantly, and the bundle stores the
world it planned in. A snapshot is tuples of floats and strings (robot joints, every
object's static model, pose and anchor, the attachments with their grasps), so taking
one reads a single PyBullet array (the joints; object poses come from the world's
Python mirror) and it compares, hashes and serialises (``as_dict``) as data.
Restoring diffs against the present and resets only what changed.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from tasp_cli.world._pb import p
from tasp_cli.world.objects import Anchor

if TYPE_CHECKING:
    from tasp_cli.world.scene import World


@dataclass(frozen=True)
class ObjectState:
    name: str
    model: str | None
    pos: tuple[float, ...]
    quat: tuple[float, ...]
    anchor: Anchor | None


@dataclass(frozen=True)
class Attachment:
    obj: str
    group: str
    grasp_pos: tuple[float, ...]   # object pose in the tip frame
    grasp_quat: tuple[float, ...]


@dataclass(frozen=True)
class Snapshot:
    """The whole geometric state of a world."""

    joints: tuple[float, ...]       # every movable DoF, in World.movable_joints() order
    objects: tuple[ObjectState, ...]
    attached: tuple[Attachment, ...]

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def take(w: World) -> Snapshot:
    rb, objects = w.rb, w.scene
    q = tuple(s[0] for s in p.getJointStates(w.robot, rb.movable, physicsClientId=w.client))
    for name in w._attached:
        objects.sync_pose(objects.by_name[name])
    objs = tuple(ObjectState(o.name, o.model if o.articulated else None,
                             tuple(o.pos.tolist()), tuple(o.quat.tolist()), o.anchor)
                 for o in objects.by_name.values())
    return Snapshot(q, objs, tuple(a for a, _ in w._attached.values()))


def restore(w: World, s: Snapshot) -> None:
    objects = w.scene
    want = {a.obj: a for a in s.attached}
    for name in list(w._attached):
        if w._attached[name][0] != want.get(name):
            w.detach(name)
    for st in s.objects:
        obj = objects.by_name[st.name]
        if st.model is not None and st.model != obj.model:
            objects.switch(obj, st.model)
            if obj.held:
                w._refresh_fast()
        if st.name not in want and (tuple(obj.pos.tolist()) != st.pos
                                    or tuple(obj.quat.tolist()) != st.quat):
            objects.place(obj, np.array(st.pos), np.array(st.quat))
        obj.anchor = st.anchor
    for name, att in want.items():
        if name not in w._attached:
            w.attach(name, att.group, (att.grasp_pos, att.grasp_quat))
    p.resetJointStatesMultiDof(w.robot, w.rb.movable, [[v] for v in s.joints],
                               physicsClientId=w.client)
    if w._att_fast:
        w._follow()
