"""The outer TASP loop: task plan, refine, learn, replan (docs/refinement.md).

``Refiner.refine_plan`` (refine/atam.py) refines one task plan and says what failed;
this module turns the failure into facts (refine/learn.py), chooses where to replan
from (the refinement graph) and keeps the loop probabilistically complete: facts are
evidence under a sample budget, so before giving up it retries once without the failure
facts (obstruction facts were shown, and stay), with a larger budget. A task plan that
teaches a new obstruction fact does not count against the task-plan budget: the budget
bounds fruitless plans, not the size of the problem.

The refinement graph: its nodes are refined prefixes of task plans. After a failure
at step k that taught something, the plan from the root is searched first; when it
does not already start with the failed plan's prefix up to k, the next plan is
searched from the deepest node before k whose symbolic state the new facts leave
valid (``TaskProblem.at_step``), and kept when it is no longer than the root's (so
plans never get longer for it); the refined prefix is reused from the step cache.
``RefineSettings.replan`` = ``root`` replans from the root only (measured in
docs/refinement.md).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from tasp_cli.errors import TimeLimitError, UserError
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.refine.atam import Failure, Outcome, OutcomeStatus, Progress, Refiner, _Clock
from tasp_cli.refine.prefetch import FirstPlan
from tasp_cli.refine.settings import RefineSettings

#: inner nodes tried (deepest first) before the plan from the root is taken
NODE_TRIES = 4


class Loop:
    """One run of the loop on a loaded problem, in a world built from it."""

    def __init__(self, lp: LoadedProblem, settings: RefineSettings, say: Progress,
                 first: FirstPlan | None, clock: _Clock, world: Any) -> None:
        from tasp_cli.symbolic.task import TaskProblem

        self.lp, self.settings, self.say, self.first, self.clock = (
            lp, settings, say, first, clock)
        self.world = world
        if first is None:
            t0 = time.perf_counter()
            self.tp = TaskProblem.from_loaded(lp, initial_poses=settings.learning)
            clock.add("task_compile", time.perf_counter() - t0)
        else:
            self.tp = first.task
            clock.add("task_compile", first.compile_s)
        self.ref = Refiner(lp, world, settings, say)
        self.ref.clock = clock
        self.ref.grasp_poses = dict(self.tp.vocab.grasp_poses)
        self.best: Outcome | None = None
        self.last_failure: Failure | None = None
        self.curve: list[dict[str, float]] = []
        self.plans_tried = 0
        #: the optimal search ran out of its budget once in this run (``_search``)
        self.optimal_spent = False
        self.round_ = 0
        self.revisited = False
        self.learned: list[Any] = []
        self.budget = settings.max_task_plans + settings.anytime_plans
        #: (plan, step): where the last failure taught something, for the graph
        self.frontier: tuple[tuple[Any, ...], int] | None = None
        self.stats: dict[str, Any] = {"replanned_from_node": 0, "failure_facts": 0,
                                      "budget_retries": 0, "optimal_spent_at_plan": None}

    # ------------------------------------------------------------------ run
    def run(self) -> Outcome:
        from tasp_cli.symbolic.results import SolveStatus

        while self.plans_tried < self.budget:
            self.clock.check()
            res, plan = self._next_plan()
            if res.status is SolveStatus.TIMEOUT:
                raise TimeLimitError(f"time limit reached while task planning: {res.reason}")
            if res.status is not SolveStatus.SOLVED:
                if self.plans_tried == 0 and not self.tp.facts:
                    raise res.no_plan_error()
                if self._revisit("no task plan respects the learned facts"):
                    continue
                break
            self.plans_tried += 1
            self.say(f"task plan {self.plans_tried}: {len(plan)} steps, "
                     f"{len(self.tp.facts)} facts")
            refs, i, failure = self.ref.refine_plan(plan, self.round_)
            if refs is not None:
                if self._solved(plan, refs):
                    break
                continue
            assert failure is not None
            shown_before = self._shown()
            learned = self._learn(plan, i, failure)
            if shown_before < self._shown() <= self.settings.max_facts:
                self.budget += 1   # a plan that showed a new obstruction paid for itself
            if learned == 0:
                self.frontier = None
                self.round_ += 1           # nothing learned: fresh samples next time
                # the next task plan is this one again: never with the same budget
                # (Refiner.retry_unlearned grows it once, or says it cannot help)
                if not self.ref.retry_unlearned(failure) and (
                        failure.diagnosis.get("definite")
                        or not self._revisit("nothing more to learn")):
                    break
        if self.best is None and self.plans_tried >= self.budget and \
                self._revisit("the task-plan budget is spent"):
            return self.run()
        return self._outcome()

    def _solved(self, plan: Sequence[Any], refs: list[Any]) -> bool:
        """Record a refined plan; True when the loop is done."""
        out = Outcome(OutcomeStatus.SOLVED, tuple(plan), refs, self.tp, list(self.tp.facts))
        self.curve.append({"plan": self.plans_tried, "steps": len(plan),
                           "action_cost": round(out.cost[0], 6),
                           "motion_length": round(out.cost[1], 4),
                           "elapsed_s": round(time.perf_counter() - self.clock.t0, 3)})
        if self.best is None or out.cost < self.best.cost:
            self.best = out
        if self.settings.anytime_plans <= 0 or self.plans_tried >= self.budget:
            return True
        self.round_ += 1           # look for a cheaper refinement with fresh samples
        self.frontier = None
        return False

    # ------------------------------------------------------------ planning
    def _search(self, tp: Any) -> Any:
        first = self.first
        if first is not None and not first.taken and first.task is tp:
            res, searched_s = first.result()     # searched while the world was built
            self.clock.add("task_planning", searched_s)
            return res
        from tasp_cli.symbolic import solve

        t1 = time.perf_counter()
        planner = self.settings.planner
        if planner == solve.AUTO and self.optimal_spent:
            planner = solve.SATISFICING
        res = tp.solve(planner, time_limit=self.clock.remaining())
        self.clock.add("task_planning", time.perf_counter() - t1)
        if planner == solve.AUTO and res.stats.calls > 1:
            # the optimal search spent its budget; the task only grows harder as facts
            # are added, so later searches of this run go straight to lama-first
            self.optimal_spent = True
            self.stats["optimal_spent_at_plan"] = self.plans_tried + 1
        return res

    def _next_plan(self) -> tuple[Any, tuple[Any, ...]]:
        """The next task plan: from the deepest valid node of the refinement graph when
        that is no longer than the plan from the root, else from the root."""
        from tasp_cli.symbolic.results import SolveStatus

        res = self._search(self.tp)
        frontier, self.frontier = self.frontier, None
        if frontier is None or self.settings.replan == "root" or \
                res.status is not SolveStatus.SOLVED:
            return res, tuple(res.plan)
        plan, step = frontier
        root = tuple(res.plan)
        shared = 0                 # the root's plan reuses this much of the refined prefix
        while shared < min(len(root), len(plan)) and _same(root[shared], plan[shared]):
            shared += 1
        tries = 0
        for depth in range(min(step, len(plan)), shared, -1):
            if tries >= NODE_TRIES:
                break
            try:
                node = self.tp.at_step(plan, depth)
            except UserError:              # the new facts forbid a step of this prefix
                continue
            tries += 1
            sub = self._search(node)
            if sub.status is SolveStatus.SOLVED and depth + len(sub.plan) <= len(root):
                full = (*plan[:depth], *sub.plan)
                if self.tp.validate(full):
                    self.stats["replanned_from_node"] += 1
                    self.say(f"replanning from the node before step {depth + 1}")
                    return sub, full
        return res, tuple(res.plan)

    # ------------------------------------------------------------ learning
    def _learn(self, plan: Sequence[Any], i: int, failure: Any) -> int:
        """Blame the failure, add what it teaches; the number of new facts."""
        from tasp_cli.refine.learn import failure_fact, obstruction_facts

        world, settings, tp = self.world, self.settings, self.tp
        skill_step = i + 1 if failure.blame_next and i + 1 < len(plan) else i
        found, fixed = [], []
        if settings.learning:
            skill_step, found, fixed = self.ref.blame(plan, i, failure, self.round_)
        target = plan[skill_step]
        movable = world.movable_or_articulated()
        seen = [c for c in failure.colliders if c in movable]
        self.last_failure = Failure(
            skill_step, target.skill, tuple(target.args), failure.reason,
            [o.obstructer for o in found] or (seen if not settings.learning else []),
            fixed or [c for c in failure.colliders if c not in movable], failure.diagnosis)
        self.say(f"refinement failed at {self.last_failure.describe()}")
        if not settings.learning:
            return 0
        facts = obstruction_facts(tp, plan, i, skill_step, failure, found)
        if not facts and failure.exhausted:
            # a walk's origin and a grasp's family are the step's own hidden choices:
            # the fact names them, so the other origin or family stays allowed
            skill = self.lp.manifest.model.skills[target.skill]
            whole = skill.navigate is not None or any(
                k[0] == target.skill for k in tp.vocab.grasp_poses)
            facts = [failure_fact(tp, plan, skill_step, i, failure,
                                  self.ref.settings.samples_per_step, whole_grounding=whole)]
        new = 0
        for fact in facts:
            before = len(tp.facts)
            tp.add_fact(fact)
            if len(tp.facts) > before:
                new += 1
                self.stats["failure_facts"] += fact.kind == "infeasible"
                self.say(f"learned: {fact}")
        if new:
            self.frontier = (tuple(plan), skill_step)
        return new

    def _shown(self) -> int:
        """The obstruction facts learned so far: each was shown by a changed world."""
        from tasp_cli.symbolic.obstruction import ObstructionFact

        return sum(isinstance(f, ObstructionFact) for f in self.tp.facts)

    def _revisit(self, why: str) -> bool:
        """Once, before giving up: drop the failure facts learned under a sample budget
        (evidence, not proof) and retry with twice the samples per step and fresh samples.
        Obstruction facts (shown: changing the obstructer freed the step) and definite
        failure facts (proved impossible, refine/diagnose.py) are kept: no budget
        changes them."""
        from tasp_cli.refine.cip import StepContext
        from tasp_cli.symbolic.obstruction import ObstructionFact
        from tasp_cli.symbolic.task import TaskProblem

        kept = [f for f in self.tp.facts
                if isinstance(f, ObstructionFact) or getattr(f, "definite", False)]
        if self.revisited or len(kept) == len(self.tp.facts):
            return False
        s = self.ref.settings
        grown = replace(s, samples_per_step=2 * s.samples_per_step,
                        max_step_attempts=2 * s.max_step_attempts)
        dropped = len(self.tp.facts) - len(kept)
        self.say(f"{why}; retrying without the {dropped} fact(s) learned under the "
                 f"sample budget, with {grown.samples_per_step} samples per step")
        self.revisited = True
        self.learned = list(self.tp.facts)
        self.tp = TaskProblem.from_loaded(self.lp, initial_poses=self.settings.learning)
        for f in kept:
            self.tp.add_fact(f)
        self.ref.settings = grown
        self.ref.ctx = StepContext(self.world, self.lp, grown)
        self.round_ += 1
        self.frontier = None
        self.budget = max(self.budget, self.plans_tried + max(3, self.settings.max_task_plans
                                                               // 2))
        self.stats["budget_retries"] += 1
        return True

    def _outcome(self) -> Outcome:
        tp, ref = self.tp, self.ref
        if self.best is None and self.revisited:
            for f in self.learned:             # report what was learned, even if revisited
                tp.add_fact(f)
        stats = {"task_plans": self.plans_tried, "facts": len(tp.facts),
                 "steps_refined": ref.steps_refined,
                 "step_attempts": sum(ref.step_tries.values()), "backjumps": len(ref.jump_log),
                 "backjump_log": ref.jump_log, "re_refinements": len(ref.re_refined),
                 **self.stats,
                 "phases_s": {k: round(v, 4) for k, v in sorted(self.clock.phases.items())}}
        if self.best is not None:
            self.best.stats = {**stats, "per_step": ref.per_step(self.best.plan)}
            self.best.cost_curve = self.curve
            self.best.facts = list(tp.facts)
            return self.best
        return Outcome(OutcomeStatus.REFINEMENT_FAILED, task=tp, facts=list(tp.facts),
                       failure=self.last_failure, stats=stats)


def _same(a: Any, b: Any) -> bool:
    """The same grounded step (hidden symbols included)."""
    return str(a) == str(b) and tuple(a.symbols) == tuple(b.symbols)


def refine_problem(lp: LoadedProblem, settings: RefineSettings,
                   progress: Progress | None = None, first: FirstPlan | None = None) -> Outcome:
    """The whole TASP loop on a loaded problem (see the module docstring). `first` is
    the compiled task with its first search already started (refine/prefetch.py)."""
    from tasp_cli.world.scene import World

    say = progress or (lambda _m: None)
    clock = _Clock(settings.time_limit, settings.clock_start)
    with World.from_problem(lp) as world:
        return Loop(lp, settings, say, first, clock, world).run()
