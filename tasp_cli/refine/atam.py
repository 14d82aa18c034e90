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
from typing import Any

from tasp_cli.errors import NoTaskPlanError, TimeLimitError
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.refine.blame import find_obstructions
from tasp_cli.refine.cip import StepContext, refine_manipulation
from tasp_cli.refine.navstep import refine_navigation
from tasp_cli.refine.prefetch import FirstPlan
from tasp_cli.refine.result import StepFailure, StepRefinement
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

    def describe(self) -> str:
        who = f"step {self.step + 1}, {self.skill}({', '.join(self.args)})"
        extra = ""
        if self.blamed:
            extra = f"; in the way: {', '.join(self.blamed)}"
        elif self.fixed:
            extra = f"; blocked by fixed geometry: {', '.join(self.fixed)}"
        return f"{who}: {self.reason}{extra}"


@dataclass
class Outcome:
    """A refined plan (``status`` solved) or what was learned on the way."""

    status: str                                   # solved | refinement_failed
    plan: tuple[Any, ...] = ()                    # PlanSteps
    refinements: list[StepRefinement] = field(default_factory=list)
    task: Any = None                              # the final TaskProblem
    facts: list[Any] = field(default_factory=list)
    failure: Failure | None = None
    stats: dict[str, Any] = field(default_factory=dict)
    cost_curve: list[dict[str, float]] = field(default_factory=list)

    @property
    def cost(self) -> tuple[int, float]:
        return len(self.plan), sum(r.motion_length for r in self.refinements)


class _Clock:
    def __init__(self, limit: float | None) -> None:
        self.t0 = time.perf_counter()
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
        self.progress = progress or (lambda _msg: None)
        self.cache: dict[tuple[Any, ...], tuple[StepRefinement, Any]] = {}
        self.clock = _Clock(settings.time_limit)
        self.steps_refined = 0
        #: seconds and refinement attempts per plan prefix (the last step is the step)
        self.step_time: dict[tuple[str, ...], float] = {}
        self.step_tries: dict[tuple[str, ...], int] = {}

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
    def refine_step(self, plan: Sequence[Any], i: int, key: tuple[Any, ...]
                    ) -> StepRefinement | StepFailure:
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
                                         nxt.args if nxt else None, key)
            return refine_manipulation(self.ctx, skill, step.args, key)
        finally:
            self.clock.leave("motion", t0)

    # ----------------------------------------------------------------- one plan
    def refine_plan(self, plan: Sequence[Any], round_: int
                    ) -> tuple[list[StepRefinement] | None, int, StepFailure | None]:
        """Refine every step; (refinements, -, None) or (None, failing step, failure)."""
        w = self.world
        root = w.snapshot()
        n = len(plan)
        snaps: list[Any] = [root] + [None] * n
        refs: list[StepRefinement | None] = [None] * n
        attempt = [0] * n
        rounds = max(1, self.settings.samples_per_step // 3)
        i, total, last_fail = 0, 0, (0, StepFailure("not started"))
        while i < n:
            self.clock.check()
            if total >= self.settings.max_step_attempts:
                break
            key = (round_, tuple(str(s) for s in plan[: i + 1]), attempt[i])
            w.restore(snaps[i])
            cached = self.cache.get(key)
            if cached is not None:
                res: StepRefinement | StepFailure = cached[0]
                w.restore(cached[1])
            else:
                t_step = time.perf_counter()
                res = self.refine_step(plan, i, key)
                self.step_time[key[1]] = self.step_time.get(key[1], 0.0) + \
                    time.perf_counter() - t_step
                self.step_tries[key[1]] = self.step_tries.get(key[1], 0) + 1
                total += 1
                if isinstance(res, StepRefinement):
                    self.cache[key] = (res, w.snapshot())
            if isinstance(res, StepRefinement):
                refs[i] = res
                snaps[i + 1] = w.snapshot()
                self.steps_refined += 1
                self.progress(f"refined step {i + 1}/{n}: {plan[i]}")
                i += 1
                continue
            last_fail = (i, res)
            attempt[i] += 1
            if attempt[i] < rounds:
                continue
            j = self._backjump(plan, refs, i, res)
            if j is None or attempt[j] + 1 >= 2 * rounds:
                break
            self.progress(f"step {i + 1} failed ({res.reason}); back to step {j + 1}")
            attempt[i] = 0
            attempt[j] += 1
            i = j
        if i == n and n and self.lp.model.goal_configuration:
            final = self._goal_configuration(round_)
            if isinstance(final, StepFailure):
                last_fail, i = (n - 1, final), n - 1
            else:
                last = refs[n - 1]
                assert last is not None
                refs[n - 1] = StepRefinement(
                    segments=[*last.segments, *final], events=last.events,
                    targets=last.targets, initiation=last.initiation,
                    termination=last.termination, changed=last.changed)
        w.restore(root)
        if i == n:
            return [r for r in refs if r is not None], n, None
        return None, last_fail[0], last_fail[1]

    def _goal_configuration(self, round_: int) -> list[Any] | StepFailure:
        """The final motion of each group to the problem's goal configuration (the arm
        back at home), planned after the last step, as part of its tail."""
        import numpy as np

        from tasp_cli.refine.arm import from_motion, plan_free
        from tasp_cli.refine.seeding import sub_seed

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
        groups = set(failure.detail.get("groups", ()))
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
                    if failure.detail.get("query") == "base_goals":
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
        """Bring the world to the state before step i using cached refinements."""
        for k in range(i):
            hit = [v for key, v in self.cache.items()
                   if key[0] == round_ and key[1] == tuple(str(s) for s in plan[: k + 1])]
            if not hit:
                return False
            self.world.restore(hit[-1][1])
        return True


def _groups_moved(r: StepRefinement) -> set[str]:
    """The groups whose joints a refined step moved (segments name their joints; group
    names are recovered from the joints' prefix-free membership stored in targets)."""
    return {t["group"] for t in r.targets if t.get("group")}


def refine_problem(lp: LoadedProblem, settings: RefineSettings,
                   progress: Progress | None = None, first: FirstPlan | None = None) -> Outcome:
    """The whole TASP loop on a loaded problem (see the module docstring). `first` is
    the compiled task with its first search already started (refine/prefetch.py)."""
    from tasp_cli.symbolic.obstruction import ObstructionFact, pose_symbol
    from tasp_cli.symbolic.results import SolveStatus
    from tasp_cli.symbolic.task import TaskProblem
    from tasp_cli.world.scene import World

    say = progress or (lambda _m: None)
    clock = _Clock(settings.time_limit)
    if first is None:
        t0 = time.perf_counter()
        tp = TaskProblem.from_loaded(lp, initial_poses=settings.learning)
        clock.add("task_compile", time.perf_counter() - t0)
    else:
        tp = first.task
        clock.add("task_compile", first.compile_s)
    best: Outcome | None = None
    last_failure: Failure | None = None
    curve: list[dict[str, float]] = []
    plans_tried = 0
    round_ = 0
    revisited = False
    learned: list[Any] = []
    budget = settings.max_task_plans + (settings.anytime_plans if best is None else 0)
    with World.from_problem(lp) as world:
        ref = Refiner(lp, world, settings, say)
        ref.clock = clock
        while plans_tried < budget:
            clock.check()
            if first is not None and not first.taken and first.task is tp:
                res, searched_s = first.result()     # searched while the world was built
                clock.add("task_planning", searched_s)
            else:
                t1 = time.perf_counter()
                res = tp.solve(time_limit=clock.remaining())
                clock.add("task_planning", time.perf_counter() - t1)
            if res.status is SolveStatus.TIMEOUT:
                raise TimeLimitError(f"time limit reached while task planning: {res.reason}")
            if res.status is not SolveStatus.SOLVED:
                if plans_tried == 0 and not tp.facts:
                    raise NoTaskPlanError(res.reason or "no task plan exists")
                if tp.facts and not revisited:
                    # Facts are evidence learned under a sample budget, not proof: before
                    # giving up, revisit the branch that does not assume them, with fresh
                    # samples (probabilistic completeness).
                    say("no task plan respects the learned facts; retrying without them "
                        "with fresh samples")
                    revisited = True
                    learned = list(tp.facts)
                    tp = TaskProblem.from_loaded(lp, initial_poses=settings.learning)
                    round_ += 1
                    continue
                break
            plans_tried += 1
            plan = res.plan
            say(f"task plan {plans_tried}: {len(plan)} steps, {len(tp.facts)} facts")
            refs, i, failure = ref.refine_plan(plan, round_)
            if refs is not None:
                out = Outcome("solved", plan, refs, tp, list(tp.facts))
                curve.append({"plan": plans_tried, "steps": len(plan),
                              "motion_length": round(out.cost[1], 4),
                              "elapsed_s": round(time.perf_counter() - clock.t0, 3)})
                if best is None or out.cost < best.cost:
                    best = out
                if settings.anytime_plans <= 0 or plans_tried >= budget:
                    break
                round_ += 1           # look for a cheaper refinement with fresh samples
                continue
            assert failure is not None
            skill_step = i + 1 if failure.blame_next and i + 1 < len(plan) else i
            found, fixed = [], []
            if settings.learning:
                skill_step, found, fixed = ref.blame(plan, i, failure, round_)
            target = plan[skill_step]
            seen = [c for c in failure.colliders if c in world.movable_or_articulated()]
            last_failure = Failure(skill_step, target.skill, tuple(target.args),
                                   failure.reason, [o.obstructer for o in found] or (
                                       seen if not settings.learning else []),
                                   fixed or [c for c in failure.colliders
                                             if c not in world.movable_or_articulated()])
            say(f"refinement failed at {last_failure.describe()}")
            new = 0
            state = tp.state_after(plan[:i]) if any(o.kind == "pose" for o in found) else None
            for o in found:
                where = o.state
                if o.kind == "pose":
                    # a movable is conditioned on the pose symbol it is at (its initial
                    # pose while unmoved, a placement symbol); where the task cannot
                    # name its pose, back-jumping to the step that put it there is
                    # what helps instead
                    sym = pose_symbol(tp.vocab, state or (), o.obstructer)
                    if sym is None:
                        continue
                    where = sym
                fact = ObstructionFact(
                    obstructer=o.obstructer, state=where, kind=o.kind, skill=target.skill,
                    args=tuple(target.args),
                    provenance={"plan": [str(s) for s in plan], "step": skill_step,
                                "step_refined": i, "reason": failure.reason,
                                "freed_by": o.freed_by, "contacts": o.evidence.get(
                                    "colliders", []), "query": [list(map(list, q)) for q in
                                                                failure.query],
                                **{k: o.evidence[k] for k in ("test", "with_out", "pose")
                                   if k in o.evidence}})
                before = len(tp.facts)
                tp.add_fact(fact)
                if len(tp.facts) > before:
                    new += 1
                    say(f"learned: {fact}")
            if new == 0:
                round_ += 1           # nothing learned: fresh samples next time
                if round_ > 2:
                    break
    if best is None and revisited and not tp.facts:
        for f in learned:                 # report what was learned, even if revisited
            tp.add_fact(f)
    stats = {"task_plans": plans_tried, "facts": len(tp.facts),
             "steps_refined": ref.steps_refined,
             "phases_s": {k: round(v, 4) for k, v in sorted(clock.phases.items())}}
    if best is not None:
        best.stats = {**stats, "per_step": ref.per_step(best.plan)}
        best.cost_curve = curve
        best.facts = list(tp.facts)
        return best
    return Outcome("refinement_failed", task=tp, facts=list(tp.facts), failure=last_failure,
                   stats=stats)
