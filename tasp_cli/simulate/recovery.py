"""Recovering a step's head when the world is not where the plan saw it.

Three fall-backs, in the order the runner tries them (each one when the one before
has failed), all inside the step's envelope so the task plan stays valid:

- another grasp of the grasp set (or another placement on the support), re-planned
  against the pose as observed now;
- another base pose the navigation before could have stopped at (``_restand``);
- after a grasp that closed on nothing: back out, look again and grasp again
  (``_regrasp``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from tasp_cli.bundle.format import Step
from tasp_cli.manifest.model import Skill
from tasp_cli.motion import envelope as env
from tasp_cli.simulate.executor import SkillCall
from tasp_cli.simulate.placing import placement_shifts
from tasp_cli.simulate.report import StepReport
from tasp_cli.simulate.targets import Goal, Path
from tasp_cli.skills.protocol import Status
from tasp_cli.world.transforms import angle_between

if TYPE_CHECKING:
    from tasp_cli.simulate.adjust import Adjuster
    from tasp_cli.simulate.executor import Executor
    from tasp_cli.world.scene import World


class Recovery:
    """The runner's head and its fall-backs (a mixin of :class:`Runner`)."""

    if TYPE_CHECKING:
        belief: World
        adjust: Adjuster
        ex: Executor
        m: Any
        _stands: list[np.ndarray]

        def observe(self) -> Any: ...
        def _look(self) -> Any: ...
        def goal_of(self, target: Any, group: str) -> Goal: ...
        def _follow(self, path: Path, call: SkillCall, rep: StepReport) -> bool: ...

    def _head(self, step: Step, skill: Skill, call: SkillCall, goal: Goal,
              rep: StepReport, plan: Any = None) -> Goal | None:
        """Keep or re-plan the head (another grasp of the set, another placement on the
        support when the planned one cannot be reached) and follow it; the goal it
        reached, or None with the failure in ``rep``. ``plan``: the head already planned
        to ``goal``, if it was."""
        if plan is None:
            plan = self.adjust.head(step, skill, goal, call.named)
        alts = (self._alternatives(step, skill, call, goal) + placement_shifts(goal)
                if not plan.ok else [])
        for alt in alts:
            again = self.adjust.head(step, skill, alt, call.named)
            if again.ok:   # another grasp of the same set: still inside the envelope
                plan, goal = again, alt
                call.goals = [goal]
                break
        if not plan.ok:
            plan, goal = self._restand(step, skill, call, goal, rep, plan)
        if not plan.ok:
            _fail(rep, Status.EXECUTION_FAILURE, f"head of step {step.index + 1} "
                  f"({step.skill}): {plan.failure}")
            return None
        if plan.replanned:
            rep.replanned.append("head")
        attach = any(c["kind"] == "attach" for c in call.changes)
        for k, path in enumerate(plan.paths):
            if attach and call.group and k == max(0, len(plan.paths) - 1):
                self.ex.open_gripper(call.group, call)
            if not self._follow(path, call, rep):
                return None
        call.head = plan.paths
        return goal

    def _restand(self, step: Step, skill: Skill, call: SkillCall, goal: Goal,
                 rep: StepReport, failed: Any) -> tuple[Any, Goal]:
        """No head reaches the target from where the base stopped: the object (or its
        support) is far enough from where the plan saw it that the arm's reach or a
        collision with the support rules out every grasp. Step the base to another pose
        the navigation could have ended at (carried by translation only, the planned
        pose, small steps towards the target), nearest first, and try the head again."""
        try:
            base = self.belief.group_joints("base")
        except KeyError:        # a fixed base: nowhere else to stand
            base = []
        while base and self._stands:
            stand = self._stands.pop(0)
            here = self.belief.get_positions(base)
            clear = self.belief.checker.is_valid(base, stand)   # poses the base there
            self.belief.set_positions(base, here)
            if not clear:       # inside what the belief pads: later motions would start there
                continue
            # a straight, checked step: what it would hit leaves the robot where it is
            if not self.ex.follow(Path("navigate", base, np.array([here, stand])), call).ok:
                continue
            self.observe()
            for alt in [goal, *self._alternatives(step, skill, call, goal)]:
                plan = self.adjust.head(step, skill, alt, call.named)
                if plan.ok:
                    rep.replanned.append("base")
                    call.goals = [alt]
                    return plan, alt
        return failed, goal

    def _regrasp(self, step: Step, skill: Skill, call: SkillCall, target: Any,
                 failed: Any, rep: StepReport) -> Any:
        """A grasp that closed on nothing, or on one side of the object: the object is
        not where the head was planned for (pushed on the way in, or seen off). Open the
        hand, back out along the approach just made, look again, re-plan the head to
        the object as seen now and try the grasp once more."""
        attach = [c["object"] for c in call.changes if c["kind"] == "attach"]
        head = call.head
        if len(attach) != 1 or call.group is None or not head:
            return failed
        if attach[0] in self._look().held:
            return failed
        self.ex.open_gripper(call.group, call)
        last = head[-1]
        if not self._follow(Path(last.kind, last.joints, last.points[::-1]), call, rep):
            return failed
        call.observation = self.observe()
        goal = self._head(step, skill, call, self.goal_of(target, call.group), rep)
        if goal is None:
            return failed
        rep.replanned.append("regrasp")
        return self.ex.run_skill(call)

    def _alternatives(self, step: Step, skill: Skill, call: SkillCall, goal: Goal,
                      most: int = 4) -> list[Goal]:
        """The grasp set's other grasps of the object as observed, nearest in orientation
        to the planned one first: the envelope allows any of them."""
        if skill.grasps is None:
            return []
        goals = env.grasp_goals(self.belief, self.m, skill.grasps, env.bind(skill, step.args))
        alts = [Goal(g.group, None, g.pose, g.tol_xyz, g.tol_rpy) for g in goals]
        alts = [a for a in alts if angle_between(a.pose[1], goal.pose[1]) > 1e-3]
        alts.sort(key=lambda a: angle_between(a.pose[1], goal.pose[1]))
        return alts[:most]


#: How far the base may step from where it stopped to let a head reach, m.
STAND_STEPS = (0.05, 0.1)


def stand_alternatives(goals: list[np.ndarray]) -> list[np.ndarray]:
    """Other base poses for the step after a navigation, nearest the first goal first:
    the planned goal carried by translation only (the support may have turned without
    the robot needing to), the other goals, then steps of STAND_STEPS along the base's
    own x and y. The first goal is where the navigation goes."""
    first = goals[0]
    out: list[np.ndarray] = []
    if len(goals) > 1:
        out.append(np.array([first[0], first[1], goals[-1][2]]))
        out += [np.asarray(g, dtype=float) for g in goals[1:]]
    c, s = math.cos(float(first[2])), math.sin(float(first[2]))
    for d in STAND_STEPS:
        for dx, dy in ((d, 0.0), (0.0, d), (0.0, -d), (-d, 0.0)):
            out.append(first + np.array([c * dx - s * dy, s * dx + c * dy, 0.0]))
    return out


def _fail(rep: StepReport, status: Status, reason: str) -> None:
    rep.status, rep.reason = status, reason
