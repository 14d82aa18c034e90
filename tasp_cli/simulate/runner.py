"""Walk a plan step by step on an Executor: head, skill, tail, with the checks between.

For each step the runner observes, re-resolves the step's envelope targets against
the observed poses (relative to their reference objects, as the plan stored them),
keeps or re-plans the head (adjust.py), has the executor follow it, checks that the
robot is in the initiation envelope and that the skill's preconditions hold, runs the
skill's black box, checks the termination envelope and the effects, and then keeps or
re-plans the tail. A navigation step's only motion is its path, re-planned when the
robot is elsewhere or its goal moved with the object the next step works at. The
first failure stops the run with the step, the skill and the reason.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from tasp_cli.bundle.format import Step
from tasp_cli.manifest.common import param_ref
from tasp_cli.manifest.model import AttachChange, DetachChange, ModelChange, Skill
from tasp_cli.motion import envelope as env
from tasp_cli.simulate import checks
from tasp_cli.simulate.adjust import Adjuster
from tasp_cli.simulate.executor import Executor, SkillCall
from tasp_cli.simulate.explore import Exploration
from tasp_cli.simulate.inhand import TOOL_LOOKS, HeldEstimates
from tasp_cli.simulate.mirror import sync
from tasp_cli.simulate.placing import placement_goal
from tasp_cli.simulate.recovery import Recovery, stand_alternatives
from tasp_cli.simulate.replay import PlanReplay, reference
from tasp_cli.simulate.report import RunReport, StepReport
from tasp_cli.simulate.targets import Goal, Path
from tasp_cli.skills.boundary import SkillCrash
from tasp_cli.skills.protocol import Status
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import PoseT, as_pose, compose, invert, planar, pose_from, yaw_quat

Progress = Callable[[str], None]


class Runner(Recovery):
    def __init__(self, steps: list[Step], manifest: Any, executor: Executor, belief: World,
                 replay: PlanReplay, adjuster: Adjuster, sim_clock: Callable[[], float],
                 progress: Progress | None = None, *, demos: Any | None = None,
                 explore: Exploration | None = None) -> None:
        self.steps = steps
        self.m = manifest
        self.ex = executor
        self.belief = belief
        self.replay = replay
        self.adjust = adjuster
        self.clock = sim_clock
        self.progress = progress or (lambda _msg: None)
        #: a DemoRecorder (simulate --record-demos), told when each skill starts and ends
        self.demos = demos
        self.explore = explore
        #: other base poses the last navigation could have stopped at (see _restand)
        self._stands: list[np.ndarray] = []
        self.held = HeldEstimates()

    # ------------------------------------------------------------------ plan
    def run(self, report: RunReport) -> None:
        for i, step in enumerate(self.steps):
            t0, s0 = time.perf_counter(), self.clock()
            rep = StepReport(step.index, step.skill, list(step.args))
            self.progress(f"step {step.index + 1}/{len(self.steps)}: {step.skill}"
                          f"({', '.join(step.args)})")
            self.ex.keyframe(f"step {step.index + 1} before", step)
            skill = self.m.skills[step.skill]
            nxt = self.steps[i + 1] if i + 1 < len(self.steps) else None
            try:
                if skill.navigate is not None:
                    self._navigation(step, nxt, rep)
                else:
                    self._manipulation(step, skill, rep)
            except SkillCrash as crash:   # skill or classifier code raised: the step failed
                _fail(rep, Status.EXECUTION_FAILURE, f"{step.skill} failed: {crash}")
                rep.traceback = crash.trace
            self.replay.advance(step)
            rep.wall_s = time.perf_counter() - t0
            rep.sim_time_s = self.clock() - s0
            report.steps.append(rep)
            self.ex.keyframe(f"step {step.index + 1} after", step, str(rep.status))
            if not rep.ok:
                return

    def observe(self) -> Any:
        """Look, and bring the belief up to date with what was seen."""
        obs = self._look()
        sync(self.belief, obs)
        return obs

    def _look(self) -> Any:
        """One observation, with the in-hand poses fused over the looks since each grasp
        (inhand.py)."""
        return self.held.fuse(self.ex.observe())

    # ------------------------------------------------------------------ resolution
    def call_for(self, step: Step, skill: Skill) -> SkillCall:
        binding = env.bind(skill, step.args)
        args = {k[1:]: v for k, v in binding.items()}
        objects = set(self.belief.object_names())
        named = frozenset(v for v in binding.values() if v in objects)
        tips = [t for t in step.targets if t.kind == "tip" and t.relative_to != "initiation"]
        group = tips[0].group if tips else None
        changes = resolve_changes(skill, binding, self.m, group)
        if group is None:
            group = next((c["group"] for c in changes if c["kind"] == "attach"), None)
        if group is None:
            tipped = [g for g, s in self.m.robot.groups.items() if s.tip]
            group = tipped[0] if len(tipped) == 1 else None
        tool = tuple(tips[0].tool) if tips and tips[0].tool else None
        impl = step.implementation
        return SkillCall(step, step.skill, impl.sim, args, dict(impl.params), group,
                         tool, changes, named)  # type: ignore[arg-type]

    def goal_of(self, target: Any, group: str) -> Goal:
        """A target re-resolved: its stored relative form (the target in its reference's
        frame, as planned) composed with the reference as observed now."""
        rel = pose_from(target.xyz, target.rpy)
        ref = reference(self.belief, target.relative_to, target.frame)
        pose = compose(ref, rel) if target.relative_to != "world" else rel
        tool = tuple(target.tool) if target.tool else None
        return Goal(target.group or group, tool, pose, target.tol_xyz,  # type: ignore[arg-type]
                    target.tol_rpy)

    # ------------------------------------------------------------------ manipulation
    def _manipulation(self, step: Step, skill: Skill, rep: StepReport) -> None:
        """Head, the checks at initiation, the skill, the checks at termination, tail."""
        call, goal = self._approach(step, skill, rep)
        if call is None:
            return None
        tips = [t for t in step.targets if t.kind == "tip" and t.relative_to != "initiation"]
        binding = {param_ref(k): v for k, v in call.args.items()}
        why = self._initiation(call, goal, rep)
        pre, pre_why = checks.check_classifiers(self.ex, self.m, skill.pre, binding)
        rep.checks["pre"] = pre
        if why or pre_why:
            return _fail(rep, Status.PRECONDITION_FAILURE, why or pre_why)
        init_pose = self._tool_pose(call)
        call.termination = self._termination_pose(step, init_pose)
        call.termination_tol = _termination_tol(step)
        if goal is not None:
            call.initiation = (goal.pose, goal.tol_xyz, goal.tol_rpy)
        call.trajectory = skill.implementation.trajectory
        segs = [Path.of(s) for s in step.segments if s.kind == "skill"]
        call.segment = segs[0] if segs else None
        if self.demos is not None:
            self.demos.started(call)
        out = self.ex.run_skill(call)
        if not out.ok and goal is not None and tips:
            out = self._regrasp(step, skill, call, tips[0], out, rep)
        rep.data.update(out.data)
        if rep.status is not Status.SUCCESS:
            return None
        if not out.ok:
            self._ended(False, out.message)
            return _fail(rep, out.status, f"{step.skill} failed: {out.message}")
        if not self._outcome(step, skill, call, init_pose, binding, rep):
            return None
        if out.message:
            rep.reason = out.message
        self._tail(step, skill, call, rep)
        return None

    def _approach(self, step: Step, skill: Skill, rep: StepReport
                  ) -> tuple[SkillCall | None, Goal | None]:
        """The step resolved against a fresh look and its head followed: the call and
        the initiation goal reached (None for a step without a tip target), or no call
        with the failure in ``rep``."""
        start_obs = self.observe()
        call = self.call_for(step, skill)
        if call.tool is not None and call.tool[0] in start_obs.held:
            # the skill works with the held tool's frame: look at it a few more times
            for _ in range(TOOL_LOOKS):
                start_obs = self.observe()
        call.observation = start_obs
        tips = [t for t in step.targets if t.kind == "tip" and t.relative_to != "initiation"]
        goal = self.goal_of(tips[0], call.group or "") if tips else None
        if goal is not None:
            goal = placement_goal(goal, call, self.belief, self.replay.world)
        planned = None
        if goal is not None and self.explore is not None and self.explore.covers(step.skill):
            goal, planned = self.explore.reachable(
                goal, lambda g: self.adjust.head(step, skill, g, call.named))
        call.goals = [goal] if goal else []
        if goal is not None:
            goal = self._head(step, skill, call, goal, rep, planned)
            if goal is None:
                return None, None
        return call, goal

    def _initiation(self, call: SkillCall, goal: Goal | None, rep: StepReport) -> str:
        """Why the robot is not where the skill may start (kinematic preconditions, the
        initiation envelope), or ''. The checks use the poses the step was planned
        against, not a fresh (and differently noisy) look: only the joints are read."""
        obs = self._look()
        self.belief.set_positions(list(obs.joints), list(obs.joints.values()))
        why = checks.kinematic_preconditions(call, obs)
        if not why and goal is not None:
            now = self.adjust.tool_at(goal, self.belief.get_positions(
                self.belief.group_joints(goal.group)))
            err = goal.error(now)
            rep.checks["initiation_error_m"] = round(err[0], 4)
            if not goal.holds(now):
                why = (f"the tool is {err[0] * 100:.1f} cm / {err[1]:.2f} rad from the "
                       "initiation target")
        return why

    def _outcome(self, step: Step, skill: Skill, call: SkillCall, init_pose: PoseT | None,
                 binding: dict[str, str], rep: StepReport) -> bool:
        """The termination envelope, the nominal effects and the effect classifiers;
        False with the failure in ``rep``."""
        obs = self._look()
        self.belief.set_positions(list(obs.joints), list(obs.joints.values()))
        why = self._termination(step, call, init_pose, rep)
        sync(self.belief, obs)
        contacts = {c["object"]: self.ex.resting(c["object"], c["onto"])
                    for c in call.changes if c["kind"] == "detach" and c.get("onto")}
        effects_why = checks.effects(call, obs, contacts)
        post, post_why = checks.check_classifiers(self.ex, self.m, skill.effects, binding)
        rep.checks["effects"] = post
        # a demonstration's label is the skill's own outcome and effects: the
        # termination envelope is what learning from it is meant to find
        self._ended(not (effects_why or post_why), effects_why or post_why)
        why = why or effects_why
        if why or post_why:
            _fail(rep, Status.POSTCONDITION_FAILURE, why or post_why)
            return False
        return True

    def _tail(self, step: Step, skill: Skill, call: SkillCall, rep: StepReport) -> None:
        """Keep or re-plan the tail and follow it."""
        if call.group is None:
            return
        tail = self.adjust.tail(step, skill, call.group, call.named)
        if not tail.ok:
            _fail(rep, Status.EXECUTION_FAILURE, f"tail of step {step.index + 1} "
                  f"({step.skill}): {tail.failure}")
            return
        if tail.replanned:
            rep.replanned.append("tail")
        for path in tail.paths:
            if not self._follow(path, call, rep):
                return

    def _ended(self, success: bool, reason: str) -> None:
        if self.demos is not None:
            self.demos.ended(success, reason)

    def _tool_pose(self, call: SkillCall) -> PoseT | None:
        if call.group is None:
            return None
        from tasp_cli.world.kinematics import tool_pose

        return tool_pose(self.belief, call.group, call.tool)

    def _termination_pose(self, step: Step, init_pose: PoseT | None) -> PoseT | None:
        terms = [t for t in step.targets if t.kind == "tip" and t.relative_to == "initiation"]
        if not terms or init_pose is None:
            return None
        return compose(init_pose, as_pose(terms[0].xyz, _quat(terms[0].rpy)))

    def _termination(self, step: Step, call: SkillCall, init_pose: PoseT | None,
                     rep: StepReport) -> str:
        """The termination envelope: where the tool ended relative to where it began."""
        terms = [t for t in step.targets if t.kind == "tip" and t.relative_to == "initiation"]
        if not terms or init_pose is None or call.group is None:
            return ""
        t = terms[0]
        want = compose(init_pose, as_pose(t.xyz, _quat(t.rpy)))
        goal = Goal(call.group, call.tool, want, t.tol_xyz, t.tol_rpy)
        now = self._tool_pose(call)
        assert now is not None
        err = goal.error(now)
        rep.checks["termination_error_m"] = round(err[0], 4)
        if not goal.holds(now):
            return (f"the skill ended {err[0] * 100:.1f} cm / {err[1]:.2f} rad from its "
                    "termination envelope")
        return ""

    def _follow(self, path: Path, call: SkillCall, rep: StepReport) -> bool:
        motion = self.ex.follow(path, call)
        if not motion.ok:
            _fail(rep, Status.EXECUTION_FAILURE, f"{path.kind} segment of step "
                  f"{call.step.index + 1} ({call.skill}) {motion.message}")
            return False
        return True

    # ------------------------------------------------------------------ navigation
    def _navigation(self, step: Step, nxt: Step | None, rep: StepReport) -> None:
        self.observe()
        skill = self.m.skills[step.skill]
        call = self.call_for(step, skill)
        call.group = None
        seg = Path.of(step.segments[0])
        goal = seg.points[-1].copy()
        goal[2] = float(np.angle(np.exp(1j * goal[2])))
        goals = [goal]
        obj = self._base_reference(nxt)
        if obj is not None:
            moved = moved_base(goal, self.replay.reference(obj, None),
                               reference(self.belief, obj, None))
            if float(np.linalg.norm(moved[:2] - goal[:2])) > 1e-6:
                goals = [moved, goal]
        if self.explore is not None and self.explore.covers(nxt.skill if nxt else None):
            goals = [self.explore.base(g) for g in goals]
        goal = goals[0]
        self._stands = stand_alternatives(goals)
        plan = self.adjust.navigation(step, np.array(goals))
        if not plan.ok:
            return _fail(rep, Status.EXECUTION_FAILURE, f"step {step.index + 1} "
                         f"({step.skill}): {plan.failure}")
        if plan.replanned:
            rep.replanned.append("navigate")
        call.segment = plan.paths[0]
        if self.demos is not None:
            self.demos.started(call)
        out = self.ex.run_skill(call)
        rep.data.update(out.data)
        if not out.ok:
            self._ended(False, out.message)
            return _fail(rep, out.status, f"navigate segment of step {step.index + 1} "
                         f"({step.skill}) {out.message}")
        obs = self.observe()
        base = np.array([obs.joints[j] for j in self.belief.group_joints("base")])
        off = min(float(np.linalg.norm(base[:2] - g[:2])) for g in goals)
        rep.checks["base_error_m"] = round(off, 4)
        self._ended(off <= 0.02, f"the base stopped {off:.2f} m from its goal"
                    if off > 0.02 else "")
        if off > 0.02:
            return _fail(rep, Status.POSTCONDITION_FAILURE, f"the base stopped {off:.2f} m "
                         "from its goal")
        return None

    def _base_reference(self, nxt: Step | None) -> str | None:
        """The object a navigation goal is relative to: the next step's base region's
        reference, else what its first target is relative to (where the robot goes to
        work on something, it should stand where it planned to relative to that)."""
        if nxt is None:
            return None
        skill = self.m.skills[nxt.skill]
        region = env.base_region(skill)
        if region is not None:
            return env.ref(region.relative_to, env.bind(skill, nxt.args))
        objects = set(self.belief.object_names())
        for t in nxt.targets:
            if t.kind == "tip" and t.relative_to in objects:
                return t.relative_to
        return None


def moved_base(goal: np.ndarray, ref_plan: PoseT, ref_now: PoseT) -> np.ndarray:
    """A planar base goal carried along with its reference object's displacement."""
    pose = (np.array([goal[0], goal[1], 0.0]), yaw_quat(float(goal[2])))
    moved = compose(ref_now, compose(invert(ref_plan), pose))
    x, y, yaw = planar(moved)
    return np.array([x, y, yaw])


def resolve_changes(skill: Skill, binding: dict[str, str], manifest: Any,
                    group: str | None) -> list[dict[str, Any]]:
    """The skill's nominal effects with its parameters bound."""
    out: list[dict[str, Any]] = []
    for ch in (skill.envelope.changes if skill.envelope else []):
        if isinstance(ch, ModelChange):
            out.append({"kind": "model", "object": env.ref(ch.model, binding),
                        "from": ch.from_, "to": ch.to})
        elif isinstance(ch, AttachChange):
            g = env.tip_group(manifest, ch.group, binding) if ch.group else group
            out.append({"kind": "attach", "object": env.ref(ch.attach, binding), "group": g})
        elif isinstance(ch, DetachChange):
            out.append({"kind": "detach", "object": env.ref(ch.detach, binding),
                        "onto": env.ref(ch.onto, binding) if ch.onto else None})
        else:
            to = ch.to
            out.append({"kind": "release", "part": ch.release, "object": env.ref(ch.of, binding),
                        "to": {"relative_to": env.ref(to.relative_to, binding)
                               if to.relative_to != "world" else "world",
                               "xyz": list(to.xyz), "rpy": list(to.rpy)}})
    return out


def _quat(rpy: Any) -> np.ndarray:
    from tasp_cli.world.transforms import rpy_to_quat

    return rpy_to_quat(rpy)


def _fail(rep: StepReport, status: Status, reason: str) -> None:
    rep.status, rep.reason = status, reason


def _termination_tol(step: Step) -> tuple[float, float] | None:
    """The termination envelope's tolerances (m, rad), or None when it has no tip."""
    terms = [t for t in step.targets if t.kind == "tip" and t.relative_to == "initiation"]
    return (terms[0].tol_xyz, terms[0].tol_rpy) if terms else None
