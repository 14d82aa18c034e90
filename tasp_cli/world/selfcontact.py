"""Naming the robot's own parts in a collision: which joint group a link belongs to,
and which group holds an object.

Why here: a failure whose only collision is the robot with itself (one arm against
the other, or against what the other holds) has nothing to blame in the world, and a
message that names no body says nothing. Refinement reports these as "the left arm
collides with the right arm holding j0", and back-jumps to the step that left that
arm, or that grasp, where it is.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from tasp_cli.world.collision import Contact

if TYPE_CHECKING:
    from tasp_cli.world.scene import World


@dataclass(frozen=True)
class SelfContact:
    """Two parts of the robot side in collision: joint groups ("robot" for links in no
    group), with the held object on side b when that is what was hit."""

    a: str
    b: str
    held: str | None = None

    def describe(self) -> str:
        if self.held:
            return f"the {_part(self.a)} collides with the {_part(self.b)} holding {self.held}"
        return f"the {_part(self.a)} collides with the {_part(self.b)}"


def _part(group: str) -> str:
    """A joint group as people name it: "left" is the left arm, "right_arm" the right
    arm, "robot" the links in no group."""
    words = group.replace("_", " ")
    return words if words.split()[-1] in ("arm", "robot", "base", "hand", "gripper") \
        else f"{words} arm"


def group_of_link(world: World, link: str) -> str:
    """The joint group a robot link moves with: the group of the nearest joint above
    it that belongs to a group (fingers move with their arm), else "robot"."""
    rb = world.rb
    by_joint = {j: g for g in world.groups() if g != "base" for j in world.group_joints(g)}
    names = {v: k for k, v in rb.link_name.items()}
    idx = names.get(link, -1)
    joint_of = {i: n for n, i in rb.joint_index.items()}
    while idx is not None and idx >= 0:
        g = by_joint.get(joint_of.get(idx, ""))
        if g is not None:
            return g
        idx = rb.parent.get(idx, -1)
    return "robot"


def self_contacts(world: World, contacts: Iterable[Contact]) -> list[SelfContact]:
    """The contacts between robot-side parts (links, held objects), named by group."""
    held = world.attached()
    robot = world.robot_name

    def side(body: str, link: str) -> tuple[str, str | None] | None:
        if body == robot:
            return group_of_link(world, link), None
        if body in held:
            return held[body], body
        return None

    out: set[SelfContact] = set()
    for c in contacts:
        sa, sb = side(c.body_a, c.link_a), side(c.body_b, c.link_b)
        if sa is None or sb is None:
            continue
        if sa[1] is not None and sb[1] is None:       # the held object on side b
            sa, sb = sb, sa
        if sa[0] == sb[0] and sa[1] == sb[1]:
            continue
        out.add(SelfContact(sa[0], sb[0], sb[1] or sa[1]))
    return sorted(out, key=contact_order)


def contact_order(c: SelfContact) -> tuple[str, str, str]:
    """A total order for reports: ``held`` may be None, which does not compare with a
    name (a contact with and one without a held object in one failure, found by the
    fuzz test of tasp plan)."""
    return c.a, c.b, c.held or ""
