"""Hierarchical refinement, ATAM-style, with obstruction discovery.

The loop (docs/refinement.md):
1. solve the task level (with the obstruction facts learned so far);
2. refine the task plan step by step as CIPs, backtracking over samples: a step gets
   a few sample rounds; when they are exhausted, jump back to the latest earlier step
   that changed an object in the way (a placement that now blocks a reach), else stop;
3. on failure, blame: find the changeable objects whose other state frees the failing
   step, add "while o is in s, step g is blocked" facts, and replan;
4. keep refined prefixes (the refinement graph): a later task plan that starts with
   the same steps reuses them, so nothing refined is thrown away;
5. return the cheapest fully refined plan (steps, then motion length).

Every budget is a count, so the same inputs and seed give the same result; the
wall-clock limit is a failsafe reported as such.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from tasp_cli.errors import TimeLimitError
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.refine.blame import find_obstructions
from tasp_cli.refine.cip import StepContext, refine_manipulation
from tasp_cli.refine.navstep import refine_navigation
from tasp_cli.refine.prefetch import FirstPlan
from tasp_cli.refine.result import Sampled, StepFailure, StepRefinement
from tasp_cli.refine.settings import RefineSettings

Progress = Callable[[str], None]


@dataclass
class Failure:
    step: int
    skill: str
    args: tuple[str, ...]
    reason: str
    blamed: list[str] = field(default_factory=list)
    fixed: list[str] = field(default_factory=list)
    #: why, as data (refine/diagnose.py): reach, collision or joint limit
    diagnosis: dict[str, Any] = field(default_factory=dict)

    def describe(self) -> str:
        from tasp_cli.refine.diagnose import describe

        who = f"step {self.step + 1}, {self.skill}({', '.join(self.args)})"
        extra = ""
        if self.blamed:
            extra = f"; in the way: {', '.join(self.blamed)}"
        elif self.fixed:
            extra = f"; blocked by fixed geometry: {', '.join(self.fixed)}"
        why = describe(self.diagnosis) if self.diagnosis.get("kind") != "collision" else ""
        return f"{who}: {self.reason}{extra}" + (f" ({why})" if why else "")

    def to_json(self) -> dict[str, Any]:
        return {"step": self.step + 1, "skill": self.skill, "args": list(self.args),
                "reason": self.reason, "blamed": list(self.blamed),
                "fixed": list(self.fixed), "diagnosis": self.diagnosis}


class OutcomeStatus(StrEnum):
    """How a refinement run ended."""

    SOLVED = "solved"
    REFINEMENT_FAILED = "refinement_failed"


@dataclass
class Outcome:
    """A refined plan (``status`` solved) or what was learned on the way."""

    status: OutcomeStatus
    plan: tuple[Any, ...] = ()                    # PlanSteps
    refinements: list[StepRefinement] = field(default_factory=list)
    task: Any = None                              # the final TaskProblem
    facts: list[Any] = field(default_factory=list)
    failure: Failure | None = None
    stats: dict[str, Any] = field(default_factory=dict)
    cost_curve: list[dict[str, float]] = field(default_factory=list)

    @property
    def cost(self) -> tuple[float, float]:
        """Plan quality, compared in order: the sum of the skills' costs, then the motion
        length."""
        action = self.task.plan_cost(self.plan) if self.task is not None else len(self.plan)
        return float(action), sum(r.motion_length for r in self.refinements)


class _Clock:
    def __init__(self, limit: float | None, start: float | None = None) -> None:
        self.t0 = time.perf_counter() if start is None else start
        self.limit = limit
        self.phases: dict[str, float] = {}
        self._open = 0

    def check(self) -> None:
        if self.limit is not None and time.perf_counter() - self.t0 > self.limit:
            raise TimeLimitError(f"time limit of {self.limit:g} s reached during refinement")

    def remaining(self) -> float | None:
        if self.limit is None:
            return None
        return max(1e-3, self.limit - (time.perf_counter() - self.t0))

    def add(self, phase: str, dt: float) -> None:
        self.phases[phase] = self.phases.get(phase, 0.0) + dt

    def enter(self) -> float:
        """Start a phase; phases nest (blame re-refines steps), and only the outermost
        one open is charged, so the phases add up to the time spent, not more."""
        self._open += 1
        return time.perf_counter()

    def leave(self, phase: str, t0: float) -> None:
        self._open -= 1
        if self._open == 0:
            self.add(phase, time.perf_counter() - t0)


class Refiner:
    def __init__(self, lp: LoadedProblem, world: Any, settings: RefineSettings,
                 progress: Progress | None = None) -> None:
        self.lp = lp
        self.world = world
        self.settings = settings
        self.ctx = StepContext(world, lp, settings)
        #: (skill, grasp family symbol) -> grasp pose indices (Vocabulary.grasp_poses)
        self.grasp_poses: dict[tuple[str, str], tuple[int, ...]] = {}
        self.progress = progress or (lambda _msg: None)
        self.cache: dict[tuple[Any, ...], tuple[StepRefinement, Any]] = {}
        self.clock = _Clock(settings.time_limit, settings.clock_start)
        self.steps_refined = 0
        #: seconds and refinement attempts per plan prefix (the last step is the step)
        self.step_time: dict[tuple[str, ...], float] = {}
        self.step_tries: dict[tuple[str, ...], int] = {}
        #: back-jumps taken and steps refined again from another start state (all plans)
        self.jump_log: list[dict[str, Any]] = []
        #: the sample budget was grown once (retry_unlearned)
        self.grown = False
        self.re_refined: list[dict[str, Any]] = []
        from tasp_cli.refine.plansearch import Trace

        self.trace = Trace()

    def per_step(self, plan: Sequence[Any]) -> list[dict[str, Any]]:
        """Time and attempts spent on each step of ``plan`` (across backtracking and the
        task plans that shared its prefix)."""
        out = []
        for i, st in enumerate(plan):
            prefix = tuple(str(s) for s in plan[: i + 1])
            out.append({"step": i + 1, "skill": st.skill, "args": list(st.args),
                        "refine_s": round(self.step_time.get(prefix, 0.0), 4),
                        "attempts": self.step_tries.get(prefix, 0)})
        return out

    # ----------------------------------------------------------------- one step
    def refine_step(self, plan: Sequence[Any], i: int, key: tuple[Any, ...],
                    avoid: frozenset[Sampled] = frozenset()) -> StepRefinement | StepFailure:
        """One step from the world as it is; ``avoid``: samples not to take again."""
        skills = self.lp.manifest.model.skills
        step = plan[i]
        skill = skills[step.skill]
        t0 = self.clock.enter()
        try:
            if skill.navigate is not None:
                names = list(skill.params)
                to = step.args[names.index(skill.navigate.to[1:])]
                nxt = plan[i + 1] if i + 1 < len(plan) else None
                return refine_navigation(self.ctx, to, skills[nxt.skill] if nxt else None,
                                         nxt.args if nxt else None, key, avoid)
            self.ctx.grasp_only = next(
                (self.grasp_poses[(step.skill, v)] for _, v in getattr(step, "symbols", ())
                 if (step.skill, v) in self.grasp_poses), None)
            return refine_manipulation(self.ctx, skill, step.args, key, avoid)
        finally:
            self.clock.leave("motion", t0)

    # ----------------------------------------------------------------- one plan
    def refine_plan(self, plan: Sequence[Any], round_: int
                    ) -> tuple[list[StepRefinement] | None, int, StepFailure | None]:
        """Refine every step: (refinements, n, None), or (None, failing step, failure).

        The failure carries what the failing step read (``reads``: the earlier choices
        it depends on) and whether it failed after every sample and back-jump its
        budget allowed (``exhausted``); ``self.trace`` holds the back-jumps taken and
        the steps re-refined (refine/plansearch.py)."""
        from tasp_cli.refine.plansearch import search

        return search(self, plan, round_)

    def retry_unlearned(self, failure: StepFailure) -> bool:
        """Whether to refine the same task plan again after a failure that taught
        nothing: never with the same budget. A target out of reach for certain is not
        retried; otherwise the sample budget grows once (twice the samples per step,
        fresh samples; the step-attempt cap stays), and the second such failure is
        final (exit 4)."""
        from dataclasses import replace

        if failure.diagnosis.get("definite"):
            self.progress("giving up: the target is out of the arm's reach from every "
                          "base pose the step may use")
            return False
        if self.grown:
            return False
        s = self.settings
        self.settings = replace(s, samples_per_step=2 * s.samples_per_step)
        self.ctx.settings = self.settings
        self.grown = True
        self.progress(f"nothing learned: refining again with a larger budget "
                      f"({self.settings.samples_per_step} samples per step)")
        return True

    def _goal_configuration(self, round_: int) -> list[Any] | StepFailure:
        """The final motion of each group to the problem's goal configuration (the arm
        back at home), planned after the last step, as part of its tail."""
        import numpy as np

        from tasp_cli.motion.seeding import sub_seed
        from tasp_cli.refine.arm import from_motion, plan_free

        w = self.world
        goal = self.lp.model.goal_configuration or {}
        out = []
        for group, value in sorted(goal.items()):
            joints = w.group_joints(group)
            if isinstance(value, str):
                named = w.named_configuration(value)
                target = np.array([named[j] for j in joints])
            else:
                target = np.asarray(value, dtype=float)
            start = w.get_positions(joints)
            if np.allclose(start, target, atol=1e-6):
                continue
            res = plan_free(w, joints, start, target,
                            seed=sub_seed(self.settings.seed, round_, "goal", group),
                            settings=self.ctx.planner)
            if not res.solved:
                return StepFailure(f"final motion of '{group}' to the goal configuration: "
                                   f"{res.status.value}", tuple(res.blame))
            out.append(from_motion(res, "tail"))
            w.set_positions(joints, target)
        return out

    @staticmethod
    def _backjump(plan: Sequence[Any], refs: Sequence[StepRefinement | None], i: int,
                  failure: StepFailure) -> int | None:
        """The latest earlier step that changed an object in the way (moved it, switched
        its model), if it still has samples to try."""
        culprits = set(failure.colliders)
        groups = set(failure.groups)
        for j in range(i - 1, -1, -1):
            r = refs[j]
            if r is None:
                continue
            if culprits.intersection(r.changed):
                return j
            if groups.intersection(_groups_moved(r)):
                return j
        return None

    # ---------------------------------------------------------------- blame
    def blame(self, plan: Sequence[Any], i: int, failure: StepFailure, round_: int
              ) -> tuple[int, list[Any], list[str]]:
        """Re-run the prefix to step i, then retest it with candidates changed."""
        from tasp_cli.refine.blame import Obstruction

        w = self.world
        root = w.snapshot()
        t0 = self.clock.enter()
        try:
            ok = self._replay(plan, i, round_)
            if not ok:
                return i, [], []
            skill_step = i + 1 if failure.blame_next and i + 1 < len(plan) else i
            exclude = list(plan[i].args) + list(plan[skill_step].args)

            def retest() -> bool:
                snap = w.snapshot()
                key = (round_, "blame", str(plan[i]))
                try:
                    if failure.base_goals:
                        return self._free_goal(plan, i, key)
                    return isinstance(self.refine_step(plan, i, key), StepRefinement)
                finally:
                    w.restore(snap)

            found: list[Obstruction]
            found, fixed = find_obstructions(w, failure, exclude, retest)
            return skill_step, found, fixed
        finally:
            w.restore(root)
            self.clock.leave("blame", t0)

    def _free_goal(self, plan: Sequence[Any], i: int, key: tuple[Any, ...]) -> bool:
        from tasp_cli.refine.navstep import any_free_goal

        skills = self.lp.manifest.model.skills
        step, nxt = plan[i], plan[i + 1] if i + 1 < len(plan) else None
        skill = skills[step.skill]
        assert skill.navigate is not None
        to = step.args[list(skill.params).index(skill.navigate.to[1:])]
        return any_free_goal(self.ctx, to, skills[nxt.skill] if nxt else None,
                             nxt.args if nxt else None, key)

    def _replay(self, plan: Sequence[Any], i: int, round_: int) -> bool:
        """Bring the world to the state step i last started from (refine_plan's)."""
        t = self.trace
        if t.plan[: i + 1] != tuple(str(s) for s in plan[: i + 1]) or \
                len(t.starts) <= i or t.starts[i] is None:
            return False
        self.world.restore(t.starts[i])
        return True


def _groups_moved(r: StepRefinement) -> set[str]:
    """The groups whose joints a refined step moved (segments name their joints; group
    names are recovered from the joints' prefix-free membership stored in targets)."""
    return {t.group for t in r.targets if t.group}


def refine_problem(lp: LoadedProblem, settings: RefineSettings,
                   progress: Progress | None = None, first: FirstPlan | None = None) -> Outcome:
    """The whole TASP loop on a loaded problem: refine/loop.py (kept here for callers)."""
    from tasp_cli.refine.loop import refine_problem as run

    return run(lp, settings, progress, first)
