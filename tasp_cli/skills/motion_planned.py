"""The ``motion_planned`` skill class: navigation, grasping and placing.

Stand-ins for black boxes built around a motion planner. Their planned motions are
the CIP's head and tail (or, for navigation, the path itself), which the executor has
already run or re-planned; what is left to the skill is what a planner does not
model:

- :func:`navigate` drives the base along the (possibly re-planned) path;
- :func:`pick` lets the object go to physics, closes the gripper at its effort limit
  until the fingers stall on the object, and succeeds only if the object is held
  between two parts of the hand, then welds it to the tip where the fingers left it
  (a poor grasp stays poor: the tool frame of a skewed eraser is skewed);
- :func:`place` lets go, opens the hand, and lets the object settle by physics (if the
  open hand still touches it, the hand lifts 2 cm and it settles again); it succeeds if
  the object comes to rest upright on the support.
"""

from __future__ import annotations

import math
from typing import Any

from tasp_cli.skills.protocol import SkillContext, SkillOutcome

#: An object resting upright may tilt at most this much from how it was carried, rad.
MAX_TILT = 0.35
#: How far the hand lifts off an object it still touches after letting go, m.
LIFT = 0.02


def navigate(ctx: SkillContext) -> SkillOutcome:
    if ctx.segment is None:
        return SkillOutcome.failure("no path to follow")
    joints, path = ctx.segment
    m = ctx.move(joints, path)
    if not m.ok:
        return SkillOutcome.failure(m.message)
    return SkillOutcome.success()


def _change(ctx: SkillContext, kind: str) -> dict[str, Any] | None:
    return next((c for c in ctx.changes if c["kind"] == kind), None)


def pick(ctx: SkillContext) -> SkillOutcome:
    ch = _change(ctx, "attach")
    if ch is None:
        return SkillOutcome.failure("the skill's envelope names nothing to attach")
    obj, group = ch["object"], ch["group"] or ctx.group
    ctx.release_object(obj)
    left = ctx.gripper(group, close=True)
    touching = ctx.hand_contacts(group, obj)
    if touching < 2:
        ctx.settle([obj])
        what = "closed on nothing" if left < 1e-3 else "touches it on one side only"
        return SkillOutcome.failure(f"the gripper {what}: {obj} is not between the fingers",
                                    contacts=touching)
    ctx.attach(obj, group)
    return SkillOutcome.success(f"{obj} grasped", contacts=touching, travel_left=round(left, 4))


def place(ctx: SkillContext) -> SkillOutcome:
    ch = _change(ctx, "detach")
    if ch is None:
        return SkillOutcome.failure("the skill's envelope names nothing to release")
    obj = ch["object"]
    group = ctx.group
    if group is None:
        return SkillOutcome.failure("no hand to open")
    before = ctx.object_pose(obj)
    ctx.detach(obj)
    ctx.gripper(group, close=False)
    settled = ctx.settle([obj])
    if not settled and ctx.hand_contacts(group, obj):
        # the opened hand still touches it (a grasp that left it skewed between the
        # jaws): lift the hand clear, straight up, and let it settle again
        tip = ctx.tool_pose(group)
        ctx.move_tool(group, (tip[0] + [0.0, 0.0, LIFT], tip[1]))
        ctx.release_object(obj)
        settled = ctx.settle([obj])
    after = ctx.object_pose(obj)
    tilt = _tilt_between(before[1], after[1])
    if not settled:
        return SkillOutcome.failure(f"{obj} did not come to rest", tilt=round(tilt, 3))
    if tilt > MAX_TILT:
        return SkillOutcome.failure(f"{obj} fell over (tilted {math.degrees(tilt):.0f} deg)",
                                    tilt=round(tilt, 3))
    onto = ch.get("onto")
    if onto and not ctx.in_contact(obj, onto, 0.003):
        return SkillOutcome.failure(f"{obj} came to rest but not on {onto}")
    return SkillOutcome.success(f"{obj} placed", tilt=round(tilt, 3))


def _tilt_between(q0: Any, q1: Any) -> float:
    """Angle between the z axes of two orientations."""
    import numpy as np

    from tasp_cli.world.transforms import quat_to_matrix

    z0, z1 = quat_to_matrix(q0)[:, 2], quat_to_matrix(q1)[:, 2]
    return float(math.acos(max(-1.0, min(1.0, float(np.dot(z0, z1))))))
