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

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.manifest.model import AttachChange, DetachChange, ModelChange, Skill
from tasp_cli.motion import envelope as env
from tasp_cli.motion.planner import PlannerSettings
from tasp_cli.refine.arm import allowing, cartesian, from_motion, plan_free
from tasp_cli.refine.diagnose import ik_diagnosis, out_of_reach, own_suffix
from tasp_cli.refine.nominal import at_limit, hold_open, nominal, target_json
from tasp_cli.refine.result import (
    EventOut,
    Sampled,
    SegmentOut,
    StepFailure,
    StepRefinement,
)
from tasp_cli.refine.samples import avoid_radius, near_placement, sampled
from tasp_cli.refine.seeding import sub_seed
from tasp_cli.refine.settings import RefineSettings
from tasp_cli.world.kinematics import ik
from tasp_cli.world.scene import World
from tasp_cli.world.selfcontact import SelfContact, self_contacts
from tasp_cli.world.transforms import compose, invert


@dataclass
class StepContext:
    world: World
    lp: LoadedProblem
    settings: RefineSettings
    #: Refinement plans at three times the default step and re-validates every path at
    #: half the default (a few hundredths of a degree for the arms here; tests re-check
    #: ten times finer still): the fine check, not the search, is what must be dense, and
    #: a search at the fine step cost more than the rest of refinement (measured).
    planner: PlannerSettings = field(default_factory=lambda: PlannerSettings(
        step_scale=3.0, validate_factor=6))
    #: each movable object's orientation when it last rested (placements keep it upright)
    rest: dict[str, Any] = field(default_factory=dict)
    #: the grasp poses (indices in the skill's grasp set) the step being refined may
    #: use: the family its task-level grasp symbol names (None: every pose)
    grasp_only: tuple[int, ...] | None = None
    #: reach diagnoses already computed (refine/diagnose.py), by target
    diagnoses: dict[Any, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        from dataclasses import replace

        self.planner = replace(self.planner, max_iterations=self.settings.motion_iterations)
        for name in self.world.movable_or_articulated():
            if self.world.is_movable(name) and name not in self.world.attached():
                self.rest[name] = self.world.object_pose(name)[1]

    @property
    def manifest(self) -> Any:
        return self.lp.manifest.model


def _aabb_of(goal: env.TipGoal, r: float = 0.3) -> tuple[tuple[float, ...], tuple[float, ...]]:
    return tuple((goal.pos - r).tolist()), tuple((goal.pos + r).tolist())


def initiation_goals(ctx: StepContext, skill: Skill, binding: dict[str, str],
                     rng: np.random.Generator, avoid: frozenset[Sampled] = frozenset()
                     ) -> list[env.TipGoal]:
    """Candidate initiation targets, in the order they will be tried (none of the
    samples in ``avoid``)."""
    w, m = ctx.world, ctx.manifest
    if skill.grasps is not None:
        goals = env.grasp_goals(w, m, skill.grasps, binding)
        if ctx.grasp_only is not None:       # the family the task plan chose
            n = skill.grasps.symmetry.count
            goals = [g for i, g in enumerate(goals) if i // n in ctx.grasp_only]
        order = rng.permutation(len(goals))
        return [goals[i] for i in order]
    targets = env.tip_targets(skill.envelope.initiation.tip if skill.envelope else None)
    if targets:   # one target: each sample is another IK solution for it (keyed apart)
        return [env.resolve_tip(w, m, targets[0], binding)] * ctx.settings.samples_per_step
    detach = _change(skill, DetachChange)
    if detach is not None and detach.onto is not None:
        obj, surface = env.ref(detach.detach, binding), env.ref(detach.onto, binding)
        spec = ctx.lp.model.objects[surface].surface
        if spec is None:
            return []
        group = w.attached().get(obj)
        if group is None:
            return []
        grasp = w.grasp_of(obj)   # object in tip frame
        n = ctx.settings.samples_per_step
        poses = env.placement_poses(w, surface, obj, rng, _DRAWS * n,
                                    region=(spec.size, spec.xyz, spec.margin),
                                    rest_quat=ctx.rest.get(obj, w.object_pose(obj)[1]),
                                    avoid=[w.aabb(o) for o in _standing(w, obj, surface)])
        # nearest the arm's root first: an arm reaches near placements more often than
        # far ones, and every unreachable draw costs a full IK with restarts (measured
        # on packed_blocks: half the plate is out of reach from either side)
        if avoid:
            radius = avoid_radius(w, obj)
            poses = [(pos, quat) for pos, quat in poses if not near_placement(
                pos, avoid, radius)]
        root = _arm_root(w, group)
        dist = [float(np.hypot(*(pos[:2] - root[:2]))) for pos, _ in poses]
        poses = [poses[k] for k in sorted(range(len(poses)), key=lambda k: (dist[k], k))][:n]
        approach = None
        if skill.head and skill.head.approach:
            d = np.asarray(skill.head.approach.direction, dtype=float)
            approach = tuple((d / (np.linalg.norm(d) or 1.0) * skill.head.approach.distance
                              ).tolist())
        out = []
        for pos, quat in poses:
            tip = compose((pos, quat), invert(grasp))
            out.append(env.TipGoal(group, tip[0], tip[1], 0.005, 0.05, None, surface, None,
                                   tuple(pos.tolist()), (0.0, 0.0, 0.0), approach))
        return out
    return []


def _arm_root(w: World, group: str) -> np.ndarray:
    """Where the group's first joint is, in the world (an arm's shoulder)."""
    from tasp_cli.world._pb import p

    link = w._indices(w.group_joints(group)[:1])[0]
    return np.asarray(p.getLinkState(w.robot, link, computeForwardKinematics=1,
                                     physicsClientId=w.client)[4])


#: placement draws per sample kept: the nearest of them to the arm are tried. Why 16:
#: the nearest of many draws lie at the surface's edge nearest the arm, so objects set
#: down one after another pack along it instead of scattering over the middle (with 4,
#: five 7 cm blocks left no room for a fifth on a 27 cm plate); a draw costs a box test
_DRAWS = 16


def _standing(w: World, held: str, surface: str) -> list[str]:
    """The movable objects standing in the world (not held): placements keep clear of
    them (fixed geometry is left to the IK's exact collision check)."""
    return [o for o in w.movable_or_articulated()
            if w.is_movable(o) and o not in w.attached() and o not in (held, surface)]


def _change(skill: Skill, kind: type) -> Any:
    for ch in (skill.envelope.changes if skill.envelope else []):
        if isinstance(ch, kind):
            return ch
    return None


def _touching(ctx: StepContext, skill: Skill, binding: dict[str, str], group: str
              ) -> list[tuple[str, str]]:
    """Contacts a skill may make: its hand on the objects it names, and what it holds on
    them (the eraser on the board); never fixed scenery the skill does not name."""
    w = ctx.world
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
    return pairs


def _supports(w: World, obj: str, gap: float = 0.003) -> list[str]:
    """What ``obj`` rests on (bodies within ``gap``): a hand grasping it may brush them."""
    from tasp_cli.world._pb import p

    body = w.body_of(obj)
    out = []
    for name in w.object_names():
        if name == obj or name in w.attached():
            continue
        if p.getClosestPoints(body, w.body_of(name), gap, physicsClientId=w.client):
            out.append(name)
    return out


def refine_manipulation(ctx: StepContext, skill: Skill, args: Sequence[str],
                        key: tuple[Any, ...], avoid: frozenset[Sampled] = frozenset()
                        ) -> StepRefinement | StepFailure:
    """Try up to ``samples_per_step`` initiation samples; the first full CIP wins.

    ``avoid``: samples an earlier refinement of this step took from the same start
    state, which a later step could not live with (a back-jump): grasps are skipped,
    placements within the object's half width of one are skipped, so the re-sampled
    step really takes another choice instead of one a few millimetres away."""
    from tasp_cli.refine.seeding import stream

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
        return _no_arm_motion(ctx, skill, binding)
    colliders: list[str] = []
    reasons: list[str] = []
    groups: list[str] = []
    own: list[SelfContact] = []
    diagnosis: dict[str, Any] = {}
    definite: list[bool] = []
    kinds: list[str | None] = []
    snap = w.snapshot()
    for i, goal in enumerate(goals[: ctx.settings.samples_per_step]):
        out = _try(ctx, skill, binding, goal, (*key, i))
        if isinstance(out, StepRefinement):
            out.choice = sampled(skill, goal)
            return out
        w.restore(snap)
        reasons.append(out.reason)
        colliders += [c for c in out.colliders if c not in colliders]
        groups += [g for g in out.detail.get("groups", []) if g not in groups]
        own += [c for c in out.self_contacts if c not in own]
        definite.append(bool(out.diagnosis.get("definite")))
        kinds.append(out.diagnosis.get("kind"))
        if out.diagnosis and not diagnosis:
            diagnosis = dict(out.diagnosis)
    if len(goals) < ctx.settings.samples_per_step and not all(k == "reach" for k in kinds):
        # the surface had room for fewer placements than asked: what stands on it is in
        # the way too (a back-jump can move the latest of them). Not when every one
        # left was out of reach: there is room, only not from where the base stands,
        # so the step jumps to the base pose it read (another side of the table)
        full = _full_surface(ctx, skill, binding)
        if full is not None:
            colliders += [c for c in full.colliders if c not in colliders]
    query = tuple(_aabb_of(g) for g in goals[:4])
    if diagnosis.get("kind") == "reach":
        # out of reach for certain only if every sample was (no other sample may work)
        diagnosis["definite"] = bool(definite) and all(definite)
    return StepFailure(reason=_summary(reasons), colliders=tuple(colliders), query=query,
                       detail={"groups": groups} if groups else {}, self_contacts=tuple(own),
                       diagnosis=diagnosis)


def _full_surface(ctx: StepContext, skill: Skill, binding: dict[str, str]
                  ) -> StepFailure | None:
    """A placement skill whose surface has no room left: the objects on it are in the
    way, so refinement jumps back to the step that put the latest of them there."""
    detach = _change(skill, DetachChange)
    if detach is None or detach.onto is None:
        return None
    w = ctx.world
    obj, surface = env.ref(detach.detach, binding), env.ref(detach.onto, binding)
    if obj not in w.attached() or ctx.lp.model.objects[surface].surface is None:
        return None
    s_lo, s_hi = w.aabb(surface)
    on = []
    for o in _standing(w, obj, surface):
        lo, hi = w.aabb(o)
        if np.all(lo[:2] < s_hi[:2]) and np.all(s_lo[:2] < hi[:2]) and lo[2] >= s_hi[2] - 0.01:
            on.append(o)
    return StepFailure(f"no free placement left on '{surface}'", tuple(on))


def _summary(reasons: list[str]) -> str:
    counts: dict[str, int] = {}
    for r in reasons:
        counts[r] = counts.get(r, 0) + 1
    return "; ".join(f"{r} ({n}x)" if n > 1 else r for r, n in counts.items())


def _ik(ctx: StepContext, goal: env.TipGoal, key: tuple[Any, ...], seed_q: Any = None,
        ignore: frozenset[str] = frozenset()) -> Any:
    from tasp_cli.refine.seeding import stream

    return ik(ctx.world, goal.group, goal.pos, goal.quat, goal.tol_xyz, goal.tol_rpy,
              stream(ctx.settings.seed, *key, "ik"), tool=goal.tool,
              max_restarts=ctx.settings.ik_restarts, seed=seed_q, ignore=ignore)


def _try(ctx: StepContext, skill: Skill, binding: dict[str, str], goal: env.TipGoal,
         key: tuple[Any, ...]) -> StepRefinement | StepFailure:
    w, m = ctx.world, ctx.manifest
    group = goal.group
    joints = w.group_joints(group)
    named = frozenset(v for v in binding.values() if v in w.object_names())
    touching = _touching(ctx, skill, binding, group)
    q_start = w.get_positions(joints)
    init_target = target_json(goal, w)   # before the head moves what the hands hold
    far = out_of_reach(ctx, skill, binding, goal)
    if far is not None:
        return far
    with allowing(w, touching):
        final = _ik(ctx, goal, key, ignore=named)
    if not final.ok:
        hit = sorted({n for c in final.contacts for n in (c.body_a, c.body_b)}
                     - {w.robot_name, *w.attached()})
        own = tuple(self_contacts(w, final.contacts))
        return StepFailure(f"no IK solution at the initiation target ({final.status.value})"
                           + own_suffix(own), tuple(hit),
                           detail={"groups": _other_groups(ctx, group, final.contacts)},
                           self_contacts=own,
                           diagnosis=ik_diagnosis(ctx, skill, binding, goal, final))
    q_init = final.q
    moves = bool(env.tip_targets(skill.envelope.termination.tip if skill.envelope else None))
    if moves and at_limit(w, joints, q_init):
        q_init = _off_limits(ctx, goal, joints, q_init, key, named, touching)
    if moves and at_limit(w, joints, q_init):
        # how a held tool is held decides that: the step that last moved this arm (the
        # grasp) is where a back-jump can help
        from tasp_cli.refine.diagnose import joint_limit

        return StepFailure("the initiation puts a joint at its limit (no room for the skill)",
                           detail={"groups": [group]} if goal.tool else {},
                           diagnosis=joint_limit(w, joints, q_init))
    segments: list[SegmentOut] = []
    q_pre = q_init
    if goal.approach is not None:
        pre = env.TipGoal(**{**goal.__dict__, "pos": env.offset_pose(goal.pose,
                                                                     goal.approach)[0]})
        pre_ik = _ik(ctx, pre, (*key, "pre"), seed_q=q_init)
        if not pre_ik.ok:
            hit = sorted({n for c in pre_ik.contacts for n in (c.body_a, c.body_b)}
                         - {w.robot_name, *w.attached()})
            own = tuple(self_contacts(w, pre_ik.contacts))
            return StepFailure(f"no IK solution at the pre-pose ({pre_ik.status.value})"
                               + own_suffix(own), tuple(hit),
                               detail={"groups": _other_groups(ctx, group, pre_ik.contacts)},
                               self_contacts=own, diagnosis=ik_diagnosis(ctx, skill, binding, pre,
                                                                pre_ik))
        q_pre = pre_ik.q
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
    segments.append(from_motion(head, "head"))
    if goal.approach is not None:
        w.set_positions(joints, q_pre)
        pre_pose = _tool_pose(w, goal)
        with allowing(w, touching):
            seg, hit, q_end = cartesian(w, group, q_pre, pre_pose, goal.pose, "head",
                                        tool=goal.tool, rng=_rng(ctx, key, "approach"))
        if seg is None:
            return StepFailure("the straight approach collides", tuple(hit))
        segments.append(seg)
        q_init = q_end
    w.set_positions(joints, q_init)
    init_tool = _tool_pose(w, goal)
    targets = [init_target]
    # the skill's nominal motion: initiation -> termination
    q_term = q_init
    term_targets = env.tip_targets(skill.envelope.termination.tip if skill.envelope else None)
    if term_targets:
        tgoal = env.resolve_tip(w, m, term_targets[0], binding,
                                initiation={group: init_tool})
        seg, hit = nominal(ctx, group, q_init, (init_tool, goal.tool), tgoal.pose,
                            term_targets[0].via, touching, _rng(ctx, key, "skill"))
        if seg is None:
            return StepFailure("the skill's nominal motion cannot follow its envelope"
                               + (f" (hits {', '.join(hit)})" if hit else ""), tuple(hit),
                               detail={"groups": [group]} if goal.tool else {})
        segments.append(seg)
        q_term = seg.positions[-1]
        targets.append(target_json(tgoal))
    else:
        segments.append(SegmentOut("skill", tuple(joints), np.array([q_init]), np.zeros(1)))
    blocked = _sweep_blocked(ctx, skill, binding, init_tool)
    if blocked:
        return StepFailure("the skill's sweep volume is occupied", tuple(blocked))
    events, changed = _apply_changes(ctx, skill, binding, group, goal, len(segments) - 1)
    w.set_positions(joints, q_term)
    tail = _tail(ctx, skill, group, joints, q_term, touching, key)
    if isinstance(tail, StepFailure):
        return tail
    segments += tail
    return StepRefinement(segments=segments, events=events, targets=targets,
                          initiation=dict(zip(joints, map(float, q_init), strict=True)),
                          termination=dict(zip(joints, map(float, q_term), strict=True)),
                          changed=changed)


def _other_groups(ctx: StepContext, group: str, contacts: Any) -> list[str]:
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
    child = {j.name: j.child for j in _urdf_joints(ctx)}
    by_link = {child[j]: g for j, g in links.items() if j in child}
    for c in contacts:
        for body, link in ((c.body_a, c.link_a), (c.body_b, c.link_b)):
            g = by_link.get(link)
            if body == w.robot_name and g and g not in out:
                out.append(g)
    return out


def _urdf_joints(ctx: StepContext) -> list[Any]:
    from tasp_cli.manifest.urdf import read_urdf

    info = read_urdf(ctx.lp.manifest.resolve(ctx.manifest.robot.urdf))
    return list(info.joints.values())


def _rng(ctx: StepContext, key: tuple[Any, ...], what: str) -> np.random.Generator:
    from tasp_cli.refine.seeding import stream

    return stream(ctx.settings.seed, *key, what)


def _tool_pose(w: World, goal: env.TipGoal) -> Any:
    from tasp_cli.world.kinematics import tool_pose

    return tool_pose(w, goal.group, goal.tool)


def _sweep_blocked(ctx: StepContext, skill: Skill, binding: dict[str, str],
                   init_tool: Any) -> list[str]:
    if skill.envelope is None or not skill.envelope.sweep:
        return []
    w = ctx.world
    boxes = [b.aabb() for b in env.sweep_boxes(w, skill.envelope.sweep, binding, init_tool)]
    named = set(binding.values()) | set(w.attached())
    others = [n for n in w.object_names() if n not in named]
    return w.checker.overlapping(boxes, others, margin=-0.01, all_models=False)


def _apply_changes(ctx: StepContext, skill: Skill, binding: dict[str, str], group: str,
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


def _off_limits(ctx: StepContext, goal: env.TipGoal, joints: list[str], q: Any,
                key: tuple[Any, ...], named: frozenset[str], touching: list[tuple[str, str]],
                tries: int = 3, pull: float = 0.3) -> Any:
    """Another IK solution for the same target, seeded with the joints at a limit pulled
    ``pull`` rad inside it (the solver clamps at limits, so solutions gather there)."""
    w = ctx.world
    lo, hi = (np.asarray(v) for v in w.joint_limits(joints))
    seed = np.clip(np.asarray(q, dtype=float), lo + pull, hi - pull)
    for k in range(tries):
        with allowing(w, touching):
            r = _ik(ctx, goal, (*key, "off-limits", k), seed_q=seed, ignore=named)
        if r.ok and not at_limit(w, joints, r.q):
            return r.q
        if r.ok:
            seed = np.clip(np.asarray(r.q, dtype=float), lo + pull, hi - pull)
    return q


def _tail(ctx: StepContext, skill: Skill, group: str, joints: list[str], q_term: Any,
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
                                        tool=None, rng=_rng(ctx, key, "retreat"))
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


def _no_arm_motion(ctx: StepContext, skill: Skill, binding: dict[str, str]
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
    events, changed = _apply_changes(ctx, skill, binding, group, dummy, 0)
    v = dict(zip(joints, map(float, q), strict=True))
    return StepRefinement(segments=[seg], events=events, initiation=v, termination=v,
                          changed=changed)
