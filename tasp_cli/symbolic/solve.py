"""Planner engines: Fast Downward run directly, or any unified-planning engine.

Why Fast Downward directly: it is what ``up_fast_downward`` ships, run on our PDDL in a
temp dir, its translator and search started as its driver starts them (``run_driver``);
measured here it costs two short subprocesses (~0.1 s) and no unified-planning import,
where ``OneshotPlanner`` first pays the 1.2-1.4 s engine import and then ~0.2 s a call
(docs/task-level.md has the numbers). Other engines (``pyperplan``, ...) go through
unified-planning, with what they cannot handle (negative preconditions, conditional
effects) compiled away and their plans mapped back.

Engines return raw steps ``(action, args)``; ``task.py`` maps them into the user's terms.
The process tree of each call lives in its own session, so the wall-clock failsafe can kill
the search binary as well as the driver, and nothing it prints reaches our stdout.
"""

from __future__ import annotations

import contextlib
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


def _fd_root() -> Path:
    """``downward/`` inside the installed up_fast_downward (found without importing it:
    its ``__init__`` imports unified-planning's engines)."""
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise UserError("Fast Downward is not installed (pip install up-fast-downward)")
    return Path(next(iter(spec.submodule_search_locations))) / "downward"


def driver_path() -> Path:
    """Fast Downward's own driver script, ``fast-downward.py``."""
    path = _fd_root() / "fast-downward.py"
    if not path.is_file():
        raise UserError(f"Fast Downward's driver is missing from the installation: {path}")
    return path


@dataclass(frozen=True)
class Components:
    """Fast Downward's two components as the driver runs them: the translator (a Python
    package) and the search binary."""

    bin_dir: Path
    search: Path

    def translate_cmd(self) -> list[str]:
        # -I -S: the translator needs only the standard library; skipping site (and the
        # user's environment) saves ~20 ms of start-up on every call.
        boot = (f"import runpy, sys; sys.path.insert(0, {str(self.bin_dir)!r}); "
                "sys.argv[0] = 'translate'; "
                "runpy.run_module('fast_downward.translate', run_name='__main__')")
        return [sys.executable, "-I", "-S", "-c", boot,
                "domain.pddl", "problem.pddl", "--sas-file", "output.sas"]


def components() -> Components | None:
    """The translator and search of the installed build; None when the layout is not
    the one expected (then the driver script is used, at one more process per call)."""
    bin_dir = _fd_root() / "builds" / "release" / "bin"
    search = bin_dir / "downward"
    if (bin_dir / "fast_downward" / "translate" / "__main__.py").is_file() \
            and os.access(search, os.X_OK):
        return Components(bin_dir, search)
    return None


#: The optimal search: A* on the larger of LM-cut and a Cartesian-abstraction (CEGAR)
#: heuristic, both admissible. Why both: LM-cut alone is blind to what must be undone
#: (a door opened to pass and closed again for a fact "while d is open, GoTo p is
#: blocked"): on 24 rooms it expanded 45k states in 5.3 s where the abstraction, refined
#: on exactly those flaws, expanded 99 (0.76 s in all, docs/task-level.md); where the
#: abstraction is weak LM-cut still guides. The abstraction's size is bounded by counts
#: (CEGAR's own 1M transitions, no time limit), so the same task gives the same plan.
OPTIMAL_SEARCH = "astar(max([lmcut(), cegar()]))"


def search_args(planner: str) -> list[str]:
    """The search options of a configuration: our optimal A* (``OPTIMAL_SEARCH``), or
    the driver's own ``lama-first`` alias (read from the installed driver, not copied)."""
    if planner != SATISFICING:
        return ["--search", OPTIMAL_SEARCH]
    # aliases.py imports its package, so its ALIASES literal is read, not imported
    return _alias((_fd_root() / "driver" / "aliases.py").read_text(), "lama-first")


def _alias(text: str, name: str) -> list[str]:
    """``ALIASES[name] = [...]`` from aliases.py, evaluated as a literal."""
    import ast

    for node in ast.parse(text).body:
        if (isinstance(node, ast.Assign) and len(node.targets) == 1
                and isinstance(node.targets[0], ast.Subscript)
                and isinstance(node.targets[0].slice, ast.Constant)
                and node.targets[0].slice.value == name):
            value = ast.literal_eval(node.value)
            if isinstance(value, list) and all(isinstance(v, str) for v in value):
                return value
    raise UserError(f"Fast Downward's driver has no '{name}' alias")


def run_driver(domain: str, problem: str, planner: str, *, deadline: Deadline,
               budget: float | None = None) -> EngineRun:
    """One Fast Downward call. ``budget`` bounds the search's CPU time in whole seconds (the
    driver's resolution; exit 23 -> Outcome.BUDGET); the deadline is enforced on the wall
    clock by killing the process group.

    Why the components directly: the driver is a Python process that starts the
    translator (another) and then the search; running the two ourselves, exactly as the
    driver does, saves a Python start-up and the driver's imports (~0.1 s a call,
    measured in docs/task-level.md). The exit codes are the driver's.
    """
    left = deadline.remaining()
    if left is not None and left <= 0:
        return EngineRun(Outcome.TIMEOUT, [], message="time limit reached before the search")
    comp = components()
    from tasp_cli import hardstop

    with tempfile.TemporaryDirectory(prefix="tasp-fd-") as tmp, hardstop.scratch(tmp):
        Path(tmp, "domain.pddl").write_text(domain)
        Path(tmp, "problem.pddl").write_text(problem)
        if comp is None:
            code, output = _run_driver_script(tmp, planner, deadline, budget)
        else:
            code, output = _translate(comp, tmp, deadline)
            if code == 0:
                cmd = [str(comp.search), *search_args(planner),
                       "--internal-plan-file", "sas_plan"]
                code, more = _run(cmd, tmp, deadline, Path(tmp, "output.sas"), budget)
                output += more
        if code is None:
            return EngineRun(Outcome.TIMEOUT, [], message="time limit reached during the search")
        plan_file = Path(tmp, "sas_plan")
        plan_text = plan_file.read_text() if plan_file.is_file() else ""
    if code == 0 and plan_text:
        from tasp_cli.symbolic.pddl import parse_plan

        return EngineRun(Outcome.SOLVED, parse_plan(plan_text), optimal=planner != SATISFICING)
    if code in (10, 11, 12):
        return EngineRun(Outcome.UNSOLVABLE, [], message="search space exhausted")
    if code in (21, 23):
        return EngineRun(Outcome.BUDGET, [], message="search budget exhausted")
    if budget is not None and code in (-signal.SIGXCPU, -signal.SIGKILL):
        return EngineRun(Outcome.BUDGET, [], message="search budget exhausted")
    tail = "\n".join(output.strip().splitlines()[-8:])
    return EngineRun(Outcome.ERROR, [], message=f"Fast Downward exited with {code}:\n{tail}")


def _translate(comp: Components, tmp: str, deadline: Deadline) -> tuple[int | None, str]:
    """The translator on ``tmp``: the run's long-lived translator process
    (symbolic/translator.py), or, with ``TASP_FD_TRANSLATOR=process``, a process of its
    own per call as the driver runs it (kept to measure one against the other)."""
    if os.environ.get("TASP_FD_TRANSLATOR") == "process":
        return _run(comp.translate_cmd(), tmp, deadline, None, None)
    from tasp_cli.symbolic import translator

    left = deadline.remaining()
    if left is not None and left <= 0:
        return None, ""
    return translator.translate(comp.bin_dir, tmp, left)


def _run(cmd: list[str], cwd: str, deadline: Deadline, stdin: Path | None,
         cpu_budget: float | None) -> tuple[int | None, str]:
    """Run one component in its own session; (exit code, output), None at the deadline.

    The CPU budget is set on the child with prlimit right after it starts (as the
    driver's setrlimit does, in whole seconds: soft limit -> SIGXCPU, which the search
    catches and turns into exit 23; hard limit one second later)."""
    left = deadline.remaining()
    if left is not None and left <= 0:
        return None, ""
    from tasp_cli import hardstop

    with open(stdin or os.devnull, "rb") as fin, contextlib.ExitStack() as stack:
        with hardstop.critical():  # started and registered for the hard stop at once
            proc = subprocess.Popen(cmd, cwd=cwd, stdin=fin, stdout=subprocess.PIPE,
                                    stderr=subprocess.STDOUT, start_new_session=True)
            stack.enter_context(hardstop.child(proc.pid))
        return _wait(proc, left, cpu_budget)


def _wait(proc: subprocess.Popen[bytes], left: float | None, cpu_budget: float | None
          ) -> tuple[int | None, str]:
    if cpu_budget is not None:
        import resource

        secs = max(1, math.ceil(cpu_budget))
        with contextlib.suppress(OSError, ValueError):
            resource.prlimit(proc.pid, resource.RLIMIT_CPU, (secs, secs + 1))
    try:
        out, _ = proc.communicate(timeout=left)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return None, ""
    return proc.returncode, out.decode(errors="replace")


def _run_driver_script(tmp: str, planner: str, deadline: Deadline,
                       budget: float | None) -> tuple[int | None, str]:
    cmd = [sys.executable, str(driver_path()), "--plan-file", "sas_plan"]
    if budget is not None:
        cmd += ["--search-time-limit", f"{max(1, math.ceil(budget))}s"]  # whole CPU seconds
    if planner == SATISFICING:
        cmd += ["--alias", "lama-first", "domain.pddl", "problem.pddl"]
    else:
        cmd += ["domain.pddl", "problem.pddl", *search_args(planner)]
    return _run(cmd, tmp, deadline, None, None)


# ------------------------------------------------------------ unified-planning engines


def installed_engines() -> list[str]:
    """unified-planning engines that can solve a task in one shot."""
    from tasp_cli.symbolic.pddl import environment

    factory = environment().factory
    return sorted(n for n in factory.engines if factory.engine(n).is_oneshot_planner())


def check_planner(name: str) -> None:
    """Refuse an unknown planner name (exit 2, naming the installed ones)."""
    if name not in DRIVER_PLANNERS and name not in installed_engines():
        raise UserError(f"unknown planner '{name}': use one of "
                        f"{', '.join([*DRIVER_PLANNERS, *installed_engines()])}")


def run_up_engine(problem: Any, name: str, *, deadline: Deadline) -> EngineRun:
    """Solve a unified-planning problem through ``OneshotPlanner(name=...)``, compiling
    away what the engine lacks and mapping its plan back."""
    from tasp_cli.symbolic.upsafe import import_unified_planning

    import_unified_planning()
    from unified_planning.engines import CompilationKind, PlanGenerationResultStatus

    from tasp_cli.symbolic.pddl import environment

    env = environment()
    check_planner(name)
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
