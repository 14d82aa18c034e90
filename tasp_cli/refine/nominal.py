"""Refinement's pieces that concern the skill's motion and how a step is recorded:
the target forms plan.json stores, the nominal motion through the envelope, the
joint-limit rule for an initiation, and the hand holding something.

Why apart from cip.py: each is a small rule with one reason to change; cip.py composes
them into a step.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from tasp_cli.motion import envelope as env
from tasp_cli.refine.arm import allowing, cartesian, segment
from tasp_cli.refine.result import SegmentOut, TargetOut
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import angle_between, compose, invert, pose_from, quat_to_rpy


def target_out(goal: env.TipGoal, world: World | None = None) -> TargetOut:
    """A target as plan.json stores it: in the world, and relative to its reference
    (``relative_to`` and its optional ``frame``) such that composing the reference's
    pose with ``xyz``/``rpy`` gives the world target. Why computed, not copied: a
    grasp's or a placement's ``xyz``/``rpy`` describe the grasp pose in its (turned)
    grasp frame or the object on the surface, not the tip relative to the reference,
    and execution re-resolves the stored form against observed poses. ``world`` is
    the world the goal was resolved in (needed unless the target is relative to the
    initiation or the world frame, whose ``xyz``/``rpy`` are already that form)."""
    xyz, rpy = tuple(goal.xyz), tuple(goal.rpy)
    if goal.relative_to not in ("initiation", "world"):
        if world is None:
            raise ValueError("an object-relative target needs the world it was resolved in")
        frame = goal.frame if goal.frame in world.frames(goal.relative_to) else None
        ref = (world.frame_pose(goal.relative_to, frame) if frame
               else world.object_pose(goal.relative_to))
        declared = compose(ref, pose_from(goal.xyz, goal.rpy))
        if not (frame == goal.frame and float(np.linalg.norm(declared[0] - goal.pos)) < 1e-9
                and angle_between(declared[1], goal.quat) < 1e-9):
            # not already that form (a grasp, a placement): computed from the world
            pos, quat = compose(invert(ref), goal.pose)
            xyz, rpy = tuple(pos.tolist()), tuple(quat_to_rpy(quat))
    else:
        frame = goal.frame
    return TargetOut("tip", goal.group, goal.relative_to, frame,
                     (goal.tool[0], goal.tool[1]) if goal.tool else None,
                     tuple(float(v) for v in xyz), tuple(float(v) for v in rpy),
                     goal.tol_xyz, goal.tol_rpy, tuple(goal.pos.tolist()),
                     tuple(goal.quat.tolist()))


def nominal(ctx: Any, group: str, q_init: Any, start: tuple[Any, Any], end: Any,
             via: Sequence[Sequence[float]], touching: list[tuple[str, str]],
             rng: np.random.Generator) -> tuple[SegmentOut | None, list[str]]:
    """The skill's nominal motion: straight lines of the tool (the initiation's: the tip
    or a held object's frame) from ``start`` = (its pose, the tool) through the
    termination's ``via`` positions (in the initiation frame, at its orientation) to
    ``end``, IK seeded along the way, as one skill segment."""
    w = ctx.world
    init_tool, tool = start
    poses = [compose(init_tool, (np.asarray(v, dtype=float), np.array([0.0, 0.0, 0.0, 1.0])))
             for v in via] + [end]
    q, pose0 = np.asarray(q_init, dtype=float), init_tool
    rows: list[np.ndarray] = []
    for pose1 in poses:
        with allowing(w, touching):
            seg, hit, q_end = cartesian(w, group, q, pose0, pose1, "skill", tool=tool,
                                        rng=rng)
        if seg is None or q_end is None:
            return None, hit
        rows += list(seg.positions[1:] if rows else seg.positions)
        q, pose0 = np.asarray(q_end), pose1
    if len(poses) == 1:
        return seg, []
    return segment(w, w.group_joints(group), np.array(rows), "skill"), []


def at_limit(w: World, joints: list[str], q: Any, margin: float = 0.02) -> bool:
    """A configuration within ``margin`` (rad or m) of a joint limit: a black box that
    starts there has no room to adapt (a grasp a few mm off, a jar a little elsewhere),
    however well the nominal motion fits."""
    lo, hi = w.joint_limits(joints)
    q = np.asarray(q, dtype=float)
    return bool(np.any(q - np.asarray(lo) < margin) or np.any(np.asarray(hi) - q < margin))


def hold_open(ctx: Any, group: str) -> None:
    """Fingers that hold something stand around it, not closed through it: the gripper
    is not planned, and closed fingers inside a held jar fill the mouth a knife dips
    into. Open is where they are set (the outermost they reach), unless open collides
    with something other than what they hold; then they stay as they were."""
    w = ctx.world
    spec = ctx.manifest.robot.groups[group].gripper
    if spec is None or not spec.joints:
        return
    joints = list(spec.joints)
    before = w.get_positions(joints)
    if not w.checker.is_valid(joints, list(spec.open)):
        w.set_positions(joints, before)
