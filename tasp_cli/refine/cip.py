"""Refine one grounded manipulation skill as a Composable Interaction Primitive.

head (planned, free space -> a pre-pose -> a straight approach into the initiation
envelope) | the black-box skill (its nominal motion from the envelope: initiation to
termination) | tail (a straight retreat, then a planned motion to a named
configuration). The skill's nominal geometric effects (attach, detach, static model
switches) are applied to the world between the segments, so the next step sees them.

Every choice is sampled from the step's own random stream and the number of samples
is a count, so a given seed always gives the same refinement. A failure says why and
names what was in the way, for blame.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from tasp_cli.manifest.model import DetachChange, Skill
from tasp_cli.motion import envelope as env
from tasp_cli.motion.seeding import sub_seed
from tasp_cli.refine.arm import allowing, cartesian, from_motion, plan_free
from tasp_cli.refine.cipparts import (
    apply_changes,
    no_arm_motion,
    off_limits,
    other_groups,
    step_ik,
    step_rng,
    sweep_blocked,
    tail_of,
    tool_pose,
)
from tasp_cli.refine.diagnose import ik_diagnosis, out_of_reach, own_suffix
from tasp_cli.refine.initiation import aabb_of, change_of, initiation_goals, standing
from tasp_cli.refine.nominal import at_limit, nominal, target_out
from tasp_cli.refine.result import (
    Sampled,
    SegmentOut,
    StepFailure,
    StepRefinement,
)
from tasp_cli.refine.samples import sampled
from tasp_cli.refine.stepcontext import StepContext
from tasp_cli.world.scene import World
from tasp_cli.world.selfcontact import SelfContact, self_contacts

__all__ = ["StepContext", "refine_manipulation"]


def allowed_contacts(w: World, skill: Skill, binding: dict[str, str], group: str
                     ) -> list[tuple[str, str]]:
    """Contacts a skill may make: its hand on the objects it names, and what it holds on
    them (the eraser on the board); never fixed scenery the skill does not name, but
    what a surface it sets something on stands on (see below)."""
    named = sorted({v for v in binding.values() if v in w.object_names()})
    hand = w.hand_links(group)
    grasped = [env.ref(skill.grasps.object, binding)] if skill.grasps is not None else []
    supports = sorted({s for o in grasped if o not in w.attached() for s in _supports(w, o)}
                      - set(named))
    pairs = [(o, link) for o in [*named, *supports] for link in hand]
    for held in w.attached():
        pairs += [(held, o) for o in named if o != held]
    # the object being grasped leaves what it rests on: lifted by the retreat (once
    # attached, inside the padded support for the first centimetre), it may touch it
    pairs += [(o, s) for o in grasped if o not in w.attached()
              for s in [*named, *supports] if s != o]
    # what is set down may touch what its surface stands on: the table's padding
    # reaches through a thin plate on it to the bottom of a block set on the plate
    detach = change_of(skill, DetachChange)
    if detach is not None and detach.onto is not None:
        obj, surface = env.ref(detach.detach, binding), env.ref(detach.onto, binding)
        if obj in w.attached():
            pairs += [(obj, s) for s in _beneath(w, surface) if s not in named]
    return pairs


def _beneath(w: World, surface: str) -> list[str]:
    """What ``surface`` stands on: the fixed objects touching it whose top is no higher
    than its own (both padded alike; what stands on it, or beside it, reaches higher)."""
    top = float(w.aabb(surface)[1][2])
    return sorted(n for n in w.supports(frozenset([surface]))
                  if float(w.aabb(n)[1][2]) <= top + 1e-4)


def _supports(w: World, obj: str) -> list[str]:
    """What ``obj`` rests on (and what leans on it), not held: a hand grasping it may
    brush them."""
    held = w.attached()
    return [n for n in w.touching(obj) if n not in held]


def refine_manipulation(ctx: StepContext, skill: Skill, args: Sequence[str],
                        key: tuple[Any, ...], avoid: frozenset[Sampled] = frozenset()
                        ) -> StepRefinement | StepFailure:
    """Try up to ``samples_per_step`` initiation samples (a placement twice as many: as
    many lattice cells as uniform draws); the first full CIP wins.

    ``avoid``: samples an earlier refinement of this step took from the same start
    state, which a later step could not live with (a back-jump): grasps are skipped,
    placements within the object's half width of one are skipped, so the re-sampled
    step really takes another choice instead of one a few millimetres away."""
    from tasp_cli.motion.seeding import stream

    w = ctx.world
    binding = env.bind(skill, args)
    rng = stream(ctx.settings.seed, *key, "init")
    goals = initiation_goals(ctx, skill, binding, rng, avoid)
    if avoid and skill.grasps is not None:
        goals = [g for g in goals if sampled(skill, g) not in avoid]
        if not goals:
            return StepFailure("every grasp was tried by an earlier refinement that a "
                               "later step could not use")
    if not goals:
        full = _full_surface(ctx, skill, binding)
        if full is not None:
            return full
        return no_arm_motion(ctx, skill, binding)
    misses = _Misses()
    arm_blocked: set[tuple[Any, ...]] = set()
    snap = w.snapshot()
    # a placement tries lattice cells and draws alike, samples_per_step of each
    first = sampled(skill, goals[0])
    tries = ctx.settings.samples_per_step * (2 if first and first.kind == "placement" else 1)
    for i, goal in enumerate(goals[:tries]):
        if _ik_query(goal) in arm_blocked:
            # the same target again, whose IK ended in another arm: the same query with
            # other restarts; the step that placed that arm is where help lies
            continue
        out = _try(ctx, skill, binding, goal, (*key, i))
        if isinstance(out, StepRefinement):
            out.choice = sampled(skill, goal)
            return out
        w.restore(snap)
        misses.add(out, goal)
        if misses.other_arm[-1] and out.ik_initiation:
            arm_blocked.add(_ik_query(goal))
    return misses.failure(ctx, skill, binding, goals)


@dataclasses.dataclass
class _Misses:
    """What a step's failed samples said, merged into the step's one failure: every
    collider, group and own contact once in first-seen order, the first diagnosis."""

    colliders: list[str] = dataclasses.field(default_factory=list)
    reasons: list[str] = dataclasses.field(default_factory=list)
    groups: list[str] = dataclasses.field(default_factory=list)
    own: list[SelfContact] = dataclasses.field(default_factory=list)
    diagnosis: dict[str, Any] = dataclasses.field(default_factory=dict)
    definite: list[bool] = dataclasses.field(default_factory=list)
    other_arm: list[bool] = dataclasses.field(default_factory=list)
    kinds: list[str | None] = dataclasses.field(default_factory=list)

    def add(self, out: StepFailure, goal: env.TipGoal) -> None:
        self.other_arm.append(any(g != goal.group for g in out.groups))
        self.reasons.append(out.reason)
        self.colliders += [c for c in out.colliders if c not in self.colliders]
        self.groups += [g for g in out.groups if g not in self.groups]
        self.own += [c for c in out.self_contacts if c not in self.own]
        self.definite.append(bool(out.diagnosis.get("definite")))
        self.kinds.append(out.diagnosis.get("kind"))
        if out.diagnosis and not self.diagnosis:
            self.diagnosis = dict(out.diagnosis)

    def failure(self, ctx: StepContext, skill: Skill, binding: dict[str, str],
                goals: Sequence[env.TipGoal]) -> StepFailure:
        colliders, diagnosis = self.colliders, self.diagnosis
        if len(goals) < ctx.settings.samples_per_step and \
                not all(k == "reach" for k in self.kinds):
            # the surface had room for fewer placements than asked: what stands on it is
            # in the way too (a back-jump can move the latest of them). Not when every one
            # left was out of reach: there is room, only not from where the base stands,
            # so the step jumps to the base pose it read (another side of the table)
            full = _full_surface(ctx, skill, binding)
            if full is not None:
                colliders += [c for c in full.colliders if c not in colliders]
        query = tuple(aabb_of(g) for g in goals[:4])
        if diagnosis.get("kind") == "reach":
            # out of reach for certain only if every sample was (no other may work)
            diagnosis["definite"] = bool(self.definite) and all(self.definite)
        return StepFailure(reason=_summary(self.reasons), colliders=tuple(colliders),
                           query=query, groups=tuple(self.groups),
                           self_contacts=tuple(self.own), diagnosis=diagnosis,
                           other_arm=bool(self.other_arm) and all(self.other_arm))


def _ik_query(goal: env.TipGoal) -> tuple[Any, ...]:
    """What the initiation IK of a sample depends on: samples equal in this pose the
    same IK query."""
    return (goal.group, tuple(goal.pos.tolist()), tuple(goal.quat.tolist()), goal.tol_xyz,
            goal.tol_rpy, goal.tool)


def _full_surface(ctx: StepContext, skill: Skill, binding: dict[str, str]
                  ) -> StepFailure | None:
    """A placement skill whose surface has no room left: the objects on it are in the
    way, so refinement jumps back to the step that put the latest of them there."""
    detach = change_of(skill, DetachChange)
    if detach is None or detach.onto is None:
        return None
    w = ctx.world
    obj, surface = env.ref(detach.detach, binding), env.ref(detach.onto, binding)
    if obj not in w.attached() or ctx.lp.model.objects[surface].surface is None:
        return None
    s_lo, s_hi = w.aabb(surface)
    on = []
    for o in standing(w, obj, surface):
        lo, hi = w.aabb(o)
        if np.all(lo[:2] < s_hi[:2]) and np.all(s_lo[:2] < hi[:2]) and lo[2] >= s_hi[2] - 0.01:
            on.append(o)
    return StepFailure(f"no free placement left on '{surface}'", tuple(on))


def _summary(reasons: list[str]) -> str:
    counts: dict[str, int] = {}
    for r in reasons:
        counts[r] = counts.get(r, 0) + 1
    return "; ".join(f"{r} ({n}x)" if n > 1 else r for r, n in counts.items())



def _try(ctx: StepContext, skill: Skill, binding: dict[str, str], goal: env.TipGoal,
         key: tuple[Any, ...]) -> StepRefinement | StepFailure:
    """One initiation sample as a whole CIP: initiation (and pre-pose) IK, head, the
    skill's nominal motion, its effects on the world, tail."""
    w = ctx.world
    group = goal.group
    joints = w.group_joints(group)
    named = frozenset(v for v in binding.values() if v in w.object_names())
    touching = allowed_contacts(w, skill, binding, group)
    q_start = w.get_positions(joints)
    init_target = target_out(goal, w)   # before the head moves what the hands hold
    far = out_of_reach(ctx, skill, binding, goal)
    if far is not None:
        return far
    ends = _initiation(ctx, skill, binding, goal, key, named, touching)
    if isinstance(ends, StepFailure):
        return ends
    q_init, q_pre = ends
    # The approach, the skill's nominal motion and its sweep are checked before the head
    # is planned: they fail far more often than the head does (a scoop that cannot
    # follow its envelope from this grasp) and cost a fraction of an OMPL query, which
    # is then spent only on samples that can still succeed. Every query has its own
    # seed, so the order changes no result.
    ahead = _after_head(ctx, skill, binding, goal, key, touching, q_pre, q_init, init_target)
    if isinstance(ahead, StepFailure):
        return ahead
    after, q_init, q_term, targets = ahead
    q_here = w.get_positions(joints)
    w.set_positions(joints, q_start)
    head = _head(ctx, goal, key, touching, q_start, q_pre)
    if isinstance(head, StepFailure):
        return head
    segments = [head, *after]
    w.set_positions(joints, q_here)
    events, changed = apply_changes(ctx, skill, binding, group, goal, len(segments) - 1)
    w.set_positions(joints, q_term)
    tail = tail_of(ctx, skill, group, joints, q_term, touching, key)
    if isinstance(tail, StepFailure):
        return tail
    segments += tail
    return StepRefinement(segments=segments, events=events, targets=targets,
                          initiation=dict(zip(joints, map(float, q_init), strict=True)),
                          termination=dict(zip(joints, map(float, q_term), strict=True)),
                          changed=changed)


def _ik_failure(ctx: StepContext, skill: Skill, binding: dict[str, str], goal: env.TipGoal,
                res: Any, where: str) -> StepFailure:
    w = ctx.world
    own = tuple(self_contacts(w, res.contacts))
    return StepFailure(f"no IK solution at the {where} ({res.status.value})" + own_suffix(own),
                       tuple(sorted(w.checker.touched(res.contacts))),
                       groups=tuple(other_groups(ctx, goal.group, res.contacts)),
                       self_contacts=own, diagnosis=ik_diagnosis(ctx, skill, binding, goal, res))


def _initiation(ctx: StepContext, skill: Skill, binding: dict[str, str], goal: env.TipGoal,
                key: tuple[Any, ...], named: frozenset[str], touching: list[tuple[str, str]]
                ) -> tuple[Any, Any] | StepFailure:
    """The initiation configuration (off the joint limits when the skill moves) and the
    pre-pose's (the initiation's when there is no straight approach)."""
    w = ctx.world
    group = goal.group
    joints = w.group_joints(group)
    with allowing(w, touching):
        final = step_ik(ctx, goal, key, ignore=named)
    if not final.ok:
        return dataclasses.replace(
            _ik_failure(ctx, skill, binding, goal, final, "initiation target"),
            ik_initiation=True)
    q_init = final.q
    moves = bool(env.tip_targets(skill.envelope.termination.tip if skill.envelope else None))
    if moves and at_limit(w, joints, q_init):
        q_init = off_limits(ctx, goal, joints, q_init, key, named, touching)
    if moves and at_limit(w, joints, q_init):
        # how a held tool is held decides that: the step that last moved this arm (the
        # grasp) is where a back-jump can help
        from tasp_cli.refine.diagnose import joint_limit

        return StepFailure("the initiation puts a joint at its limit (no room for the skill)",
                           groups=(group,) if goal.tool else (),
                           diagnosis=joint_limit(w, joints, q_init))
    if goal.approach is None:
        return q_init, q_init
    pre = env.TipGoal(**{**goal.__dict__, "pos": env.offset_pose(goal.pose, goal.approach)[0]})
    pre_ik = step_ik(ctx, pre, (*key, "pre"), seed_q=q_init)
    if not pre_ik.ok:
        return _ik_failure(ctx, skill, binding, pre, pre_ik, "pre-pose")
    return q_init, pre_ik.q


def _head(ctx: StepContext, goal: env.TipGoal, key: tuple[Any, ...],
          touching: list[tuple[str, str]], q_start: Any, q_pre: Any
          ) -> SegmentOut | StepFailure:
    """The head: a planned motion to the pre-pose (the initiation without a straight
    approach)."""
    w = ctx.world
    joints = w.group_joints(goal.group)
    # Without a straight approach the head itself ends touching the skill's objects
    # (a hand on a lid): those contacts, and only those, are allowed along it.
    with allowing(w, touching if goal.approach is None else []):
        head = plan_free(w, joints, q_start, q_pre,
                         seed=sub_seed(ctx.settings.seed, *key, "head"), settings=ctx.planner)
    if not head.solved:
        own = tuple(self_contacts(w, w.checker.contacts_at(joints, q_start))) \
            if head.status.value == "invalid_start" else ()
        w.set_positions(joints, q_start)
        return StepFailure(f"head motion: {head.status.value}" + own_suffix(own), tuple(head.blame),
                           self_contacts=own)
    return from_motion(head, "head")


def _after_head(ctx: StepContext, skill: Skill, binding: dict[str, str], goal: env.TipGoal,
                key: tuple[Any, ...], touching: list[tuple[str, str]], q_pre: Any,
                q_init: Any, init_target: Any
                ) -> tuple[list[SegmentOut], Any, Any, list[Any]] | StepFailure:
    """The straight approach from the pre-pose, the skill's nominal motion and the sweep
    check: (segments, initiation, termination, targets) or the failure. The world is
    left as the nominal motion leaves it."""
    w = ctx.world
    joints = w.group_joints(goal.group)
    segments: list[SegmentOut] = []
    if goal.approach is not None:
        w.set_positions(joints, q_pre)
        pre_pose = tool_pose(w, goal)
        with allowing(w, touching):
            seg, hit, q_end = cartesian(w, goal.group, q_pre, pre_pose, goal.pose, "head",
                                        tool=goal.tool, rng=step_rng(ctx, key, "approach"))
        if seg is None:
            return StepFailure("the straight approach collides", tuple(hit))
        segments.append(seg)
        q_init = q_end
    w.set_positions(joints, q_init)
    init_tool = tool_pose(w, goal)
    targets = [init_target]
    q_term = q_init
    skill_seg = _skill_motion(ctx, skill, binding, goal, key, touching, q_init, init_tool)
    if isinstance(skill_seg, StepFailure):
        return skill_seg
    seg, tgoal = skill_seg
    segments.append(seg)
    if tgoal is not None:
        q_term = seg.positions[-1]
        targets.append(target_out(tgoal))
    blocked = sweep_blocked(ctx, skill, binding, init_tool)
    if blocked:
        return StepFailure("the skill's sweep volume is occupied", tuple(blocked))
    return segments, q_init, q_term, targets


def _skill_motion(ctx: StepContext, skill: Skill, binding: dict[str, str], goal: env.TipGoal,
                  key: tuple[Any, ...], touching: list[tuple[str, str]], q_init: Any,
                  init_tool: Any) -> tuple[SegmentOut, env.TipGoal | None] | StepFailure:
    """The skill's nominal motion, initiation -> termination, and its termination goal
    (a one-point segment and None for a skill whose envelope does not move the tip)."""
    w, group = ctx.world, goal.group
    joints = w.group_joints(group)
    term_targets = env.tip_targets(skill.envelope.termination.tip if skill.envelope else None)
    if not term_targets:
        return SegmentOut("skill", tuple(joints), np.array([q_init]), np.zeros(1)), None
    tgoal = env.resolve_tip(w, ctx.manifest, term_targets[0], binding,
                            initiation={group: init_tool})
    seg, hit = nominal(ctx, group, q_init, (init_tool, goal.tool), tgoal.pose,
                        term_targets[0].via, touching, step_rng(ctx, key, "skill"))
    if seg is None:
        return StepFailure("the skill's nominal motion cannot follow its envelope"
                           + (f" (hits {', '.join(hit)})" if hit else ""), tuple(hit),
                           groups=(group,) if goal.tool else ())
    return seg, tgoal
