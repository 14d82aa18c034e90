"""The pieces of a CIP after its initiation sample: IK queries keyed by the step,
a joint off its limit, the skill's sweep and model changes applied to the world, the
tail (a straight retreat, then a planned motion to a named configuration), and a skill
that moves no arm. cip.py strings them together.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tasp_cli.manifest.model import AttachChange, DetachChange, ModelChange, Skill
from tasp_cli.motion import envelope as env
from tasp_cli.motion.seeding import sub_seed
from tasp_cli.refine.arm import allowing, cartesian, from_motion, plan_free
from tasp_cli.refine.nominal import at_limit, hold_open
from tasp_cli.refine.result import (
    EventOut,
    SegmentOut,
    StepFailure,
    StepRefinement,
)
from tasp_cli.refine.stepcontext import StepContext
from tasp_cli.world.kinematics import ik
from tasp_cli.world.scene import World


def step_ik(ctx: StepContext, goal: env.TipGoal, key: tuple[Any, ...], seed_q: Any = None,
        ignore: frozenset[str] = frozenset()) -> Any:
    from tasp_cli.motion.seeding import stream

    return ik(ctx.world, goal.group, goal.pos, goal.quat, goal.tol_xyz, goal.tol_rpy,
              stream(ctx.settings.seed, *key, "ik"), tool=goal.tool,
              max_restarts=ctx.settings.ik_restarts, seed=seed_q, ignore=ignore)



def other_groups(ctx: StepContext, group: str, contacts: Any) -> list[str]:
    """Other joint groups of the robot in the way (an arm holding the jar): a step that
    last moved one of them is where a back-jump can help."""
    w = ctx.world
    links: dict[str, str] = {}
    for g in ctx.manifest.robot.groups:
        if g == group:
            continue
        for j in w.group_joints(g):
            links[j] = g
    out: list[str] = []
    child = {j.name: j.child for j in urdf_joints(ctx)}
    by_link = {child[j]: g for j, g in links.items() if j in child}
    for c in contacts:
        for body, link in ((c.body_a, c.link_a), (c.body_b, c.link_b)):
            g = by_link.get(link)
            if body == w.robot_name and g and g not in out:
                out.append(g)
    return out


def urdf_joints(ctx: StepContext) -> list[Any]:
    from tasp_cli.manifest.urdf import read_urdf

    info = read_urdf(ctx.lp.manifest.resolve(ctx.manifest.robot.urdf))
    return list(info.joints.values())


def step_rng(ctx: StepContext, key: tuple[Any, ...], what: str) -> np.random.Generator:
    from tasp_cli.motion.seeding import stream

    return stream(ctx.settings.seed, *key, what)


def tool_pose(w: World, goal: env.TipGoal) -> Any:
    from tasp_cli.world.kinematics import tool_pose

    return tool_pose(w, goal.group, goal.tool)


def sweep_blocked(ctx: StepContext, skill: Skill, binding: dict[str, str],
                   init_tool: Any) -> list[str]:
    if skill.envelope is None or not skill.envelope.sweep:
        return []
    w = ctx.world
    boxes = [b.aabb() for b in env.sweep_boxes(w, skill.envelope.sweep, binding, init_tool)]
    named = set(binding.values()) | set(w.attached())
    others = [n for n in w.object_names() if n not in named]
    return w.checker.overlapping(boxes, others, margin=-0.01, all_models=False)


def apply_changes(ctx: StepContext, skill: Skill, binding: dict[str, str], group: str,
                   goal: env.TipGoal, after: int) -> tuple[list[EventOut], tuple[str, ...]]:
    w = ctx.world
    events: list[EventOut] = []
    changed: list[str] = []
    for ch in (skill.envelope.changes if skill.envelope else []):
        if isinstance(ch, ModelChange):
            obj = env.ref(ch.model, binding)
            w.set_model(obj, ch.to)
            events.append(EventOut(after, "model", obj, state=ch.to))
        elif isinstance(ch, AttachChange):
            obj = env.ref(ch.attach, binding)
            g = env.tip_group(ctx.manifest, ch.group, binding) if ch.group else group
            w.attach(obj, g, goal.grasp)
            hold_open(ctx, g)
            events.append(EventOut(after, "attach", obj, group=g))
        elif isinstance(ch, DetachChange):
            obj = env.ref(ch.detach, binding)
            if obj in w.attached():
                w.detach(obj)
            pos, quat = w.object_pose(obj)
            events.append(EventOut(after, "detach", obj,
                                   pose=(tuple(pos.tolist()), tuple(quat.tolist()))))
            changed.append(obj)
        else:  # a released part (a lid): recorded for execution; its geometry goes with
            # the object's static model switch
            obj = env.ref(ch.of, binding)
            events.append(EventOut(after, "release", obj, state=ch.release))
    return events, tuple(changed)


def off_limits(ctx: StepContext, goal: env.TipGoal, joints: list[str], q: Any,
                key: tuple[Any, ...], named: frozenset[str], touching: list[tuple[str, str]],
                tries: int = 3, pull: float = 0.3) -> Any:
    """Another IK solution for the same target, seeded with the joints at a limit pulled
    ``pull`` rad inside it (the solver clamps at limits, so solutions gather there)."""
    w = ctx.world
    lo, hi = (np.asarray(v) for v in w.joint_limits(joints))
    seed = np.clip(np.asarray(q, dtype=float), lo + pull, hi - pull)
    for k in range(tries):
        with allowing(w, touching):
            r = step_ik(ctx, goal, (*key, "off-limits", k), seed_q=seed, ignore=named)
        if r.ok and not at_limit(w, joints, r.q):
            return r.q
        if r.ok:
            seed = np.clip(np.asarray(r.q, dtype=float), lo + pull, hi - pull)
    return q


def tail_of(ctx: StepContext, skill: Skill, group: str, joints: list[str], q_term: Any,
          touching: list[tuple[str, str]], key: tuple[Any, ...]
          ) -> list[SegmentOut] | StepFailure:
    w = ctx.world
    out: list[SegmentOut] = []
    q = q_term
    if skill.tail and skill.tail.retreat and skill.tail.retreat.distance > 0:
        d = np.asarray(skill.tail.retreat.direction, dtype=float)
        d = d / (np.linalg.norm(d) or 1.0) * skill.tail.retreat.distance
        w.set_positions(joints, q)
        tip = w.link_pose(w.tip_link(group))
        target = env.offset_pose(tip, tuple(d.tolist()), backwards=False)
        with allowing(w, touching):
            seg, hit, q_end = cartesian(w, group, np.asarray(q), tip, target, "tail",
                                        tool=None, rng=step_rng(ctx, key, "retreat"))
        if seg is None:
            return StepFailure("the straight retreat is blocked"
                               + (f" (hits {', '.join(hit)})" if hit else ""), tuple(hit))
        out.append(seg)
        q = q_end
    then = skill.tail.then if skill.tail else None
    if then:
        named = w.named_configuration(then)
        goal_q = np.array([named.get(j, float(v)) for j, v in zip(joints, q, strict=True)])
        w.set_positions(joints, q)
        res = plan_free(w, joints, np.asarray(q), goal_q,
                        seed=sub_seed(ctx.settings.seed, *key, "tail"), settings=ctx.planner)
        if not res.solved:
            return StepFailure(f"tail motion to '{then}': {res.status.value}", tuple(res.blame))
        out.append(from_motion(res, "tail"))
        q = goal_q
    w.set_positions(joints, q)
    return out


def no_arm_motion(ctx: StepContext, skill: Skill, binding: dict[str, str]
                   ) -> StepRefinement | StepFailure:
    """A skill whose envelope puts no constraint on the tip: its effects only."""
    w = ctx.world
    group = env.tip_group(ctx.manifest, None, binding) if len(
        [g for g, s in ctx.manifest.robot.groups.items() if s.tip]) == 1 else next(
        iter(ctx.manifest.robot.groups))
    joints = w.group_joints(group)
    q = w.get_positions(joints)
    dummy = env.TipGoal(group, np.zeros(3), np.array([0, 0, 0, 1.0]), 0, 0, None, "world",
                        None, (0, 0, 0), (0, 0, 0))
    seg = SegmentOut("skill", tuple(joints), np.array([q]), np.zeros(1))
    events, changed = apply_changes(ctx, skill, binding, group, dummy, 0)
    v = dict(zip(joints, map(float, q), strict=True))
    return StepRefinement(segments=[seg], events=events, initiation=v, termination=v,
                          changed=changed)
