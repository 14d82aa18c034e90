"""The allowed-collision matrix of a world: which (body, link) pairs may always touch.

Why a module: the rules come from three sources that have to be combined once, at
build time, and pushed into Bullet (filters.py):

- the robot itself: adjacent links and pairs touching at known-free configurations
  (robot.py, :func:`self_collision_pairs`), plus the manifest's ``allowed_contacts``;
- the ground under the robot: the links that only the base moves (fixed to the root,
  or to the planar base's yaw joint) may touch fixed objects lying below them (the
  floor, grown by the robot's padding, reaches the feet that stop 1 cm above it) and,
  for a fixed base, whatever they touch at the start (the torso on the floor);
- the problem's ``allowed_contacts`` between objects (an object on its support).

Names resolve to link keys the same way everywhere (:func:`link_keys`): an object
means every shape of every static model, the robot's name means all its links, any
other name is a robot link.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tasp_cli.world._pb import p
from tasp_cli.world.filters import LinkKey
from tasp_cli.world.robot import named_configuration, self_collision_pairs

if TYPE_CHECKING:
    from tasp_cli.world.scene import World

#: Fixed objects whose top is at most this far above a base link's bottom lie "below" it.
BELOW = 0.02


def link_keys(w: World, name: str) -> list[LinkKey]:
    objects = w.scene.by_name
    if name in objects:
        return [(g.body, k) for g in objects[name].bodies.values()
                for k in range(-1, g.n_shapes - 1)]
    if name == w.robot_name:
        return [(w.robot, k) for k in w.rb.geometric]
    return [(w.robot, w.rb.link(name))]


def body_pairs(w: World, a: str, b: str) -> list[tuple[LinkKey, LinkKey]]:
    """All link-key pairs between two named things."""
    return [(x, y) for x in link_keys(w, a) for y in link_keys(w, b)]


def base_links(w: World) -> list[int]:
    """Robot links with geometry that only the base moves."""
    rb = w.rb
    roots = {rb.joint_index[rb.base_joints[2]]} if rb.base_joints else {-1}
    out = []
    for link in rb.geometric:
        cur = link
        while cur not in roots and cur != -1 and rb.fixed_joint.get(cur, False):
            cur = rb.parent[cur]
        if cur in roots:
            out.append(link)
    return out


def permanent_pairs(w: World, start: dict[str, float]) -> list[tuple[LinkKey, LinkKey]]:
    rb, cid = w.rb, w.client
    configs = [named_configuration(rb.spec, n) for n in rb.spec.configurations]
    pairs = [((rb.body, a), (rb.body, b)) for a, b in self_collision_pairs(rb, [*configs, start])]
    ground = base_links(w)
    for obj in w.scene.by_name.values():
        if obj.candidate:
            continue
        top = w.scene.aabb(obj)[1][2]
        for link in ground:
            bottom = float(np.array(p.getAABB(rb.body, link, physicsClientId=cid)[0])[2])
            touching = not rb.planar and p.getClosestPoints(rb.body, obj.body, 1e-3, link,
                                                            physicsClientId=cid)
            if top <= bottom + BELOW or touching:
                pairs += [((rb.body, link), key) for key in link_keys(w, obj.name)]
    for a, b in w.problem.model.allowed_contacts:
        pairs += body_pairs(w, a, b)
    return pairs
