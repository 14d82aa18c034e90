"""Planner engines: Fast Downward's components run directly, or any unified-planning engine.

Why Fast Downward directly: it is what ``up_fast_downward`` ships, run on our PDDL in a
temp dir (its translator, then its search binary); measured here it costs ~0.09 s a call
on a small task and no unified-planning import, where ``OneshotPlanner`` first pays the
1.2-1.4 s engine import and then ~0.2 s a call (docs/task-level.md has the numbers).
Other engines (``pyperplan``, ...) go through unified-planning, with what they cannot
handle (negative preconditions, conditional effects) compiled away and their plans
mapped back.

Engines return raw steps ``(action, args)``; ``task.py`` maps them into the user's terms.
The process tree of each call lives in its own session, so the wall-clock failsafe can kill
the search binary as well as the translator, and nothing it prints reaches our stdout.
"""

from __future__ import annotations

import importlib.util
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

from tasp_cli.errors import UserError

RawPlan = list[tuple[str, tuple[str, ...]]]

#: Our own Fast Downward configurations (driver run directly).
OPTIMAL = "fd-opt"
SATISFICING = "lama-first"
AUTO = "auto"
DRIVER_PLANNERS = (AUTO, OPTIMAL, SATISFICING)


class Outcome(StrEnum):
    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    BUDGET = "budget"  # an inner budget ran out; the caller may fall back
    TIMEOUT = "timeout"  # the wall-clock failsafe
    ERROR = "error"


@dataclass
class EngineRun:
    outcome: Outcome
    plan: RawPlan
    optimal: bool = False
    message: str = ""


class Deadline:
    """The wall-clock failsafe: remaining seconds, or None for no limit."""

    def __init__(self, limit: float | None) -> None:
        self.start = time.perf_counter()
        self.limit = limit

    def remaining(self) -> float | None:
        if self.limit is None:
            return None
        return self.limit - (time.perf_counter() - self.start)

    def expired(self) -> bool:
        left = self.remaining()
        return left is not None and left <= 0


def driver_path() -> Path:
    """``fast-downward.py`` inside the installed up_fast_downward (found without importing
    it: its ``__init__`` imports unified-planning's engines)."""
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise UserError("Fast Downward is not installed (pip install up-fast-downward)")
    path = Path(next(iter(spec.submodule_search_locations))) / "downward" / "fast-downward.py"
    if not path.is_file():
        raise UserError(f"Fast Downward's driver is missing from the installation: {path}")
    return path


#: The search options of Fast Downward's ``lama-first`` alias (its driver/aliases.py).
LAMA_FIRST = [
    "--search",
    "let(hlm, eval_modify_costs(landmark_sum(lm_factory=lm_reasonable_orders_hps(lm_rhw()),"
    "pref=false),cost_type=one),"
    "let(hff, eval_modify_costs(ff(),cost_type=one),"
    "lazy_greedy([hff,hlm],preferred=[hff,hlm],cost_type=one,reopen_closed=false)))"]
OPTIMAL_SEARCH = ["--search", "astar(lmcut())"]


def _components(driver: Path) -> tuple[Path, Path]:
    """The translator's package folder and the search binary next to the driver."""
    bin_dir = driver.parent / "builds" / "release" / "bin"
    search = bin_dir / "downward"
    if not (bin_dir / "fast_downward" / "translate").is_dir() or not search.is_file():
        raise UserError(f"Fast Downward's translator or search binary is missing from {bin_dir}")
    return bin_dir, search


def _cpu_limit(seconds: int | None) -> Any:
    """A preexec function capping the child's CPU time as the driver does (soft limit:
    SIGXCPU, which the search turns into exit 23; hard limit one second later)."""
    if seconds is None:
        return None

    def limit() -> None:
        import resource

        resource.setrlimit(resource.RLIMIT_CPU, (seconds, seconds + 1))
    return limit


def run_driver(domain: str, problem: str, planner: str, *, deadline: Deadline,
               budget: float | None = None) -> EngineRun:
    """One Fast Downward call: its translator, then its search binary, run directly.

    Why not its driver script: the driver is one more Python process (interpreter,
    ``site`` with every installed package's path hooks, the driver's imports) around the
    two components, about half of a call on this small a task (measured: 0.15 s through
    the driver, 0.09 s direct). The translator runs with ``-S``: it needs only the
    standard library and its own package. ``budget`` bounds the search's CPU time in
    whole seconds, as the driver's ``--search-time-limit`` does (exit 23 ->
    Outcome.BUDGET); the deadline is enforced on the wall clock by killing the process
    group."""
    bin_dir, search = _components(driver_path())
    options = LAMA_FIRST if planner == SATISFICING else OPTIMAL_SEARCH
    with tempfile.TemporaryDirectory(prefix="tasp-fd-") as tmp:
        Path(tmp, "domain.pddl").write_text(domain)
        Path(tmp, "problem.pddl").write_text(problem)
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(
            [str(bin_dir), *filter(None, [os.environ.get("PYTHONPATH")])])}
        translate = [sys.executable, "-S", "-m", "fast_downward.translate",
                     "domain.pddl", "problem.pddl", "--sas-file", "output.sas"]
        code, output = _call(translate, tmp, deadline, env=env)
        if code is None:
            return EngineRun(Outcome.TIMEOUT, [], message=output)
        if code == 0:
            cpu = max(1, math.ceil(budget)) if budget is not None else None  # whole seconds
            cmd = [str(search), *options, "--internal-plan-file", "sas_plan"]
            code, output = _call(cmd, tmp, deadline, stdin="output.sas", preexec=_cpu_limit(cpu))
            if code is None:
                return EngineRun(Outcome.TIMEOUT, [], message=output)
            if code in (-signal.SIGXCPU, -signal.SIGKILL) and cpu is not None:
                code = 23  # the hard CPU limit: the search did not stop gracefully
        plan_file = Path(tmp, "sas_plan")
        plan_text = plan_file.read_text() if plan_file.is_file() else ""
    if code == 0 and plan_text:
        from tasp_cli.symbolic.pddl import parse_plan

        return EngineRun(Outcome.SOLVED, parse_plan(plan_text), optimal=planner != SATISFICING)
    if code in (10, 11, 12):
        return EngineRun(Outcome.UNSOLVABLE, [], message="search space exhausted")
    if code in (21, 23):
        return EngineRun(Outcome.BUDGET, [], message="search budget exhausted")
    tail = "\n".join(output.strip().splitlines()[-8:])
    return EngineRun(Outcome.ERROR, [], message=f"Fast Downward exited with {code}:\n{tail}")


def _call(cmd: list[str], cwd: str, deadline: Deadline, *, env: dict[str, str] | None = None,
          stdin: str | None = None, preexec: Any = None) -> tuple[int | None, str]:
    """Run one component in its own session: (exit code, output), or (None, why) when
    the deadline passed (the whole process group is killed)."""
    left = deadline.remaining()
    if left is not None and left <= 0:
        return None, "time limit reached before the search"
    with open(Path(cwd, stdin)) if stdin else open(os.devnull) as inp:
        proc = subprocess.Popen(cmd, cwd=cwd, stdin=inp, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, start_new_session=True,
                                env=env, preexec_fn=preexec)
        try:
            output, _ = proc.communicate(timeout=left)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
            return None, "time limit reached during the search"
    return proc.returncode, output


# ------------------------------------------------------------ unified-planning engines


def installed_engines() -> list[str]:
    """unified-planning engines that can solve a task in one shot."""
    from tasp_cli.symbolic.pddl import environment

    factory = environment().factory
    return sorted(n for n in factory.engines if factory.engine(n).is_oneshot_planner())


def run_up_engine(problem: Any, name: str, *, deadline: Deadline) -> EngineRun:
    """Solve a unified-planning problem through ``OneshotPlanner(name=...)``, compiling
    away what the engine lacks and mapping its plan back."""
    from unified_planning.engines import CompilationKind, PlanGenerationResultStatus

    from tasp_cli.symbolic.pddl import environment

    env = environment()
    if name not in installed_engines():
        raise UserError(f"unknown planner '{name}': use one of "
                        f"{', '.join([*DRIVER_PLANNERS, *installed_engines()])}")
    engine = env.factory.engine(name)
    if not engine.supports(problem.kind) and problem.quality_metrics:
        problem = problem.clone()
        problem.clear_quality_metrics()
    mapbacks = []
    for kind, present in ((CompilationKind.CONDITIONAL_EFFECTS_REMOVING,
                           problem.kind.has_conditional_effects()),
                          (CompilationKind.NEGATIVE_CONDITIONS_REMOVING,
                           problem.kind.has_negative_conditions())):
        if present and not engine.supports(problem.kind):
            with env.factory.Compiler(problem_kind=problem.kind, compilation_kind=kind) as c:
                res = c.compile(problem, kind)
            problem = res.problem
            mapbacks.append(res.map_back_action_instance)
    if not engine.supports(problem.kind):
        raise UserError(f"planner '{name}' does not support this task, even with negative "
                        "preconditions compiled away")
    left = deadline.remaining()
    if left is not None and left <= 0:
        return EngineRun(Outcome.TIMEOUT, [], message="time limit reached before the search")
    with env.factory.OneshotPlanner(name=name) as planner:
        result = planner.solve(problem, timeout=left)
    if deadline.expired():
        return EngineRun(Outcome.TIMEOUT, [], message=f"{name} ran past the time limit")
    status = result.status
    solved = (PlanGenerationResultStatus.SOLVED_SATISFICING,
              PlanGenerationResultStatus.SOLVED_OPTIMALLY)
    if status in solved and result.plan is not None:
        steps: RawPlan = []
        for ai in result.plan.actions:
            for back in reversed(mapbacks):
                ai = back(ai)
            steps.append((ai.action.name,
                          tuple(p.object().name for p in ai.actual_parameters)))
        return EngineRun(Outcome.SOLVED, steps,
                         optimal=status == PlanGenerationResultStatus.SOLVED_OPTIMALLY)
    if status in (PlanGenerationResultStatus.UNSOLVABLE_PROVEN,
                  PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY):
        return EngineRun(Outcome.UNSOLVABLE, [], message=status.name.lower())
    if status == PlanGenerationResultStatus.TIMEOUT:
        return EngineRun(Outcome.TIMEOUT, [], message=f"{name} reached the time limit")
    return EngineRun(Outcome.ERROR, [], message=f"{name} returned {status.name}")
