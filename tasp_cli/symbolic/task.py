"""``TaskProblem``: the task level's public face for the CLI and for refinement.

One object holds a compiled task, the obstruction facts learned so far and the state it
starts from. Refinement uses it as a tree: the root is the problem as given; a node at a
plan step is ``root.at_step(plan, k)``, which starts from the symbolic state before step
``k`` and inherits the root's facts; facts added to a node stay in that node (and in nodes
made from it), each stamped with the context it was learned in.

Solving (``solve``): by default an optimal A* + LM-cut search under a small CPU budget,
falling back to lama-first followed by plan shortening; ``planner`` names another engine.
Same input, same plan: the engines are deterministic, the PDDL is emitted in sorted order.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from tasp_cli.errors import UserError
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.symbolic import analysis, solve
from tasp_cli.symbolic.compile import Compiled, Vocabulary, compile_problem
from tasp_cli.symbolic.failure import FailureFact, check_failure_fact
from tasp_cli.symbolic.ir import (
    GroundStep,
    State,
    Task,
    apply,
    simulate,
    step_action,
    valid_plan,
)
from tasp_cli.symbolic.obstruction import ObstructionFact, apply_facts, check_fact
from tasp_cli.symbolic.results import PlanStep, SolveResult, SolveStats, SolveStatus

#: CPU seconds the optimal search may use before ``auto`` falls back to lama-first.
OPTIMAL_BUDGET = 5.0

#: What refinement learns: obstruction facts and failure facts.
Fact = ObstructionFact | FailureFact


class TaskProblem:
    def __init__(self, compiled: Compiled, *, init: State | None = None,
                 facts: Sequence[Fact] = (), context: Any = "root") -> None:
        self._compiled = compiled
        self._init = compiled.task.init if init is None else frozenset(init)
        self._facts: list[Fact] = list(facts)
        self._task: Task | None = None
        self.context = context
        #: Seconds the manifest -> task compilation took (reported in solve statistics).
        self.compile_s = 0.0

    @classmethod
    def from_loaded(cls, lp: LoadedProblem, *, placements: bool | None = None,
                    initial_poses: bool = False) -> TaskProblem:
        """Compile ``lp``; ``initial_poses`` lets facts name an unmoved object's initial
        pose without placement symbols (``compile_problem``)."""
        t0 = time.perf_counter()
        out = cls(compile_problem(lp, placements=placements, initial_poses=initial_poses))
        out.compile_s = time.perf_counter() - t0
        return out

    @classmethod
    def from_file(cls, path: str | Path, *, placements: bool | None = None,
                  initial_poses: bool = False) -> TaskProblem:
        from tasp_cli.manifest.load import load_problem

        return cls.from_loaded(load_problem(path), placements=placements,
                               initial_poses=initial_poses)

    # ---------------------------------------------------------------- model

    @property
    def vocab(self) -> Vocabulary:
        return self._compiled.vocab

    @property
    def facts(self) -> tuple[Fact, ...]:
        return tuple(self._facts)

    @property
    def task(self) -> Task:
        """The task with this node's initial state and every fact encoded."""
        if self._task is None:
            base = replace(self._compiled.task, init=self._init)
            self._task = apply_facts(base, self.vocab, self._facts)
        return self._task

    def add_fact(self, fact: Fact) -> Fact:
        """Add a fact here (the root, or the node of a plan step). Its provenance gains the
        context it was learned in unless it already names one. A fact already known is
        not added twice; the known one is returned."""
        if isinstance(fact, FailureFact):
            fact = check_failure_fact(self._compiled.task, fact)
        else:
            fact = check_fact(self._compiled.task, self.vocab, fact)
        if fact in self._facts:
            return self._facts[self._facts.index(fact)]
        if "context" not in fact.provenance:
            fact = replace(fact, provenance={**fact.provenance, "context": self.context})
        self._facts.append(fact)
        self._task = None
        return fact

    # ----------------------------------------------------------- states

    def state_after(self, prefix: Sequence[PlanStep]) -> State:
        """The symbolic state after running ``prefix`` from this problem's initial state
        (without obstruction guards: a state is about the world, not about facts)."""
        state, failed = simulate(self.task, [s.ground for s in prefix])
        if failed is not None:
            raise UserError(f"step {failed + 1} of the plan prefix, {prefix[failed]}, is not "
                            "applicable")
        return frozenset(a for a in state if a[0] not in self.task.guards)

    def with_initial_state(self, state: State, *, context: Any = None) -> TaskProblem:
        """A problem that starts from ``state`` and knows this one's facts."""
        out = TaskProblem(self._compiled, init=state, facts=self._facts,
                          context=self.context if context is None else context)
        out.compile_s = self.compile_s
        return out

    def at_step(self, plan: Sequence[PlanStep], step: int) -> TaskProblem:
        """The node before step ``step`` (0-based) of ``plan``: replanning from there."""
        context = {"plan": [str(s) for s in plan], "step": step}
        return self.with_initial_state(self.state_after(plan[:step]), context=context)

    def applicable(self, step: PlanStep, state: State | None = None) -> bool:
        """Whether ``step`` may run in ``state`` (default: the initial state), facts
        included: the question an obstruction fact answers."""
        task = self.task
        cur = task.init if state is None else frozenset(state) | {
            a for a in task.init if a[0] in task.guards}
        return step_action(task, step.ground, cur) is not None

    def validate(self, plan: Sequence[PlanStep]) -> bool:
        return valid_plan(self.task, [s.ground for s in plan])

    # ---------------------------------------------------------- outputs

    def domain_pddl(self) -> str:
        from tasp_cli.symbolic.pddl import domain_text

        return domain_text(self.task)

    def problem_pddl(self) -> str:
        from tasp_cli.symbolic.pddl import problem_text

        return problem_text(self.task)

    def write_pddl(self, out_dir: str | Path) -> tuple[Path, Path]:
        from tasp_cli.atomic import write_text_atomic

        out = Path(out_dir)
        domain, problem = out / "domain.pddl", out / "problem.pddl"
        write_text_atomic(domain, self.domain_pddl())
        write_text_atomic(problem, self.problem_pddl())
        return domain, problem

    def up_problem(self) -> Any:
        """The task as a unified-planning ``Problem`` (imports its engines: ~1.3 s)."""
        from tasp_cli.symbolic.pddl import to_up

        return to_up(self.task).problem

    def steps(self, raw: Sequence[tuple[str, Sequence[str]]]) -> tuple[PlanStep, ...]:
        """Engine output (PDDL action name, arguments) -> steps in the user's terms."""
        out = []
        for name, args in raw:
            action = self.task.action(name)
            hidden = action.params[action.declared:]
            out.append(PlanStep(action.skill, tuple(args[:action.declared]),
                                tuple((p.name, v) for p, v in zip(hidden, args[action.declared:],
                                                                  strict=True)),
                                name))
        return tuple(out)

    # ------------------------------------------------------------ solve

    def solve(self, planner: str = solve.AUTO, *, time_limit: float | None = None,
              optimal_budget: float = OPTIMAL_BUDGET) -> SolveResult:
        """Find a task plan. Never raises for an unsolvable task or a time limit: the
        status says so (with the reason in words); errors in the input do raise."""
        deadline = solve.Deadline(time_limit)
        t0 = time.perf_counter()
        task = self.task
        stats = {"planner": planner, "facts": len(self._facts)}
        runs: list[solve.EngineRun] = []
        shortened_from = None
        if planner in solve.DRIVER_PLANNERS:
            domain, problem = self.domain_pddl(), self.problem_pddl()
            t1 = time.perf_counter()
            first = solve.OPTIMAL if planner != solve.SATISFICING else solve.SATISFICING
            runs.append(solve.run_driver(domain, problem, first, deadline=deadline,
                                         budget=optimal_budget if planner == solve.AUTO
                                         else None))
            if planner == solve.AUTO and runs[-1].outcome in (solve.Outcome.BUDGET,
                                                               solve.Outcome.ERROR):
                runs.append(solve.run_driver(domain, problem, solve.SATISFICING,
                                             deadline=deadline))
        else:
            up_problem = self.up_problem()
            t1 = time.perf_counter()
            runs.append(solve.run_up_engine(up_problem, planner, deadline=deadline))
        last = runs[-1]
        plan: tuple[PlanStep, ...] = ()
        if last.outcome is solve.Outcome.SOLVED:
            plan = self.steps(last.plan)
            if not last.optimal:
                short = analysis.shorten(task, [s.ground for s in plan])
                if len(short) < len(plan):
                    shortened_from = len(plan)
                    plan = self._regrounded(short)
            if not self.validate(plan):
                raise AssertionError(f"{planner} returned a plan the task does not validate: "
                                     + ", ".join(str(s) for s in plan))
        t2 = time.perf_counter()
        result_stats = SolveStats(
            compile_s=self.compile_s + t1 - t0, solve_s=t2 - t1, calls=len(runs),
            optimal=last.optimal and last.outcome is solve.Outcome.SOLVED,
            shortened_from=shortened_from, **stats)
        status = {solve.Outcome.SOLVED: SolveStatus.SOLVED,
                  solve.Outcome.UNSOLVABLE: SolveStatus.UNSOLVABLE,
                  solve.Outcome.TIMEOUT: SolveStatus.TIMEOUT,
                  solve.Outcome.BUDGET: SolveStatus.TIMEOUT}.get(last.outcome,
                                                                SolveStatus.ERROR)
        reason, why = last.message, []
        if status is SolveStatus.UNSOLVABLE:
            hints = analysis.Hints(self.vocab.kinds, self.vocab.underived)
            reason, why = analysis.explain_unsolvable(task, hints)
        return SolveResult(status, plan, result_stats, reason,
                           tuple(u.to_json() for u in why), self.plan_cost(plan))

    def plan_cost(self, plan: Sequence[PlanStep]) -> float:
        """The plan's quality at the task level: the sum of its skills' ``cost:``."""
        costs = {a.name: a.cost for a in self.task.actions}
        by_skill = {a.skill: a.cost for a in self.task.actions}
        return float(sum(costs.get(s.action, by_skill.get(s.skill, 1.0)) for s in plan))

    def _regrounded(self, steps: Sequence[GroundStep]) -> tuple[PlanStep, ...]:
        """Shortened ground steps back to plan steps, with the schema each one uses."""
        task, state, out = self.task, self.task.init, []
        for g in steps:
            action = step_action(task, g, state)
            assert action is not None
            out.append(self.steps([(action.name, g.args)])[0])
            state = apply(action, g.args, state)
        return tuple(out)


def solve_file(problem: str | Path, planner: str = solve.AUTO,
               time_limit: float | None = None, since: float | None = None) -> SolveResult:
    """``tasp plan --task-only``: the solved result, or the error of its exit code (3 no
    task plan, with the unreachable goal literals explained; 5 time limit; 1 a planner
    that failed). The time limit counts from ``since`` (a ``time.perf_counter()``; the
    CLI passes its process's start), else from the call, loading included."""
    from tasp_cli.errors import InternalError, TimeLimitError

    start = time.perf_counter() if since is None else since
    tp = TaskProblem.from_file(problem)
    left = None if time_limit is None else max(time_limit - (time.perf_counter() - start), 0.0)
    result = tp.solve(planner, time_limit=left)
    if result.status is SolveStatus.UNSOLVABLE:
        raise result.no_plan_error()
    if result.status is SolveStatus.TIMEOUT:
        limit = f" of {time_limit:g} s" if time_limit is not None else ""
        raise TimeLimitError(f"time limit{limit} reached ({result.reason})")
    if result.status is not SolveStatus.SOLVED:
        raise InternalError(f"planner '{planner}' failed: {result.reason}")
    return result
