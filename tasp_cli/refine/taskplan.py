"""The task-level commands: ``tasp compile`` and ``tasp plan --task-only``.

Why in refine (beside ``run.py``, ``tasp plan``'s entry): the CLI parses arguments and
renders; everything between the problem file and the symbolic layer goes through the
planning library, so cli/ imports no package below refine, simulate and learn.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class Compiled:
    """``tasp compile``'s result: the two PDDL files and the task's size."""

    domain: Path
    problem: Path
    objects: int
    actions: int

    def to_json(self) -> dict[str, Any]:
        return {"domain": str(self.domain), "problem": str(self.problem),
                "objects": self.objects, "actions": self.actions}


def compile_problem(problem: Path, out: Path) -> Compiled:
    """Compile a problem and its manifest to DIR/domain.pddl and DIR/problem.pddl."""
    from tasp_cli.symbolic.task import TaskProblem

    tp = TaskProblem.from_file(problem)
    domain, prob = tp.write_pddl(out)
    return Compiled(domain, prob, len(tp.task.objects), len(tp.task.actions))


@dataclass(frozen=True)
class TaskPlan:
    """``tasp plan --task-only``'s result: the steps as the manifest names them, the
    result document's data, and the one-line summary."""

    steps: tuple[str, ...]
    data: dict[str, Any]
    message: str


def plan_task(problem: Path, planner: str, time_limit: float | None, *,
              since: float) -> TaskPlan:
    """The task plan of a problem, without geometric refinement (``since``: the process
    start, from which the time limit counts). Raises the symbolic layer's errors (no
    task plan: exit 3; the time limit: exit 5)."""
    from tasp_cli import hardstop
    from tasp_cli.symbolic.task import solve_file

    result = solve_file(problem, planner, time_limit, since=since)
    hardstop.disarm()   # solved: printing the plan is not cut short by the hard stop
    s = result.stats
    quality = "optimal" if s.optimal else (
        f"shortened from {s.shortened_from}" if s.shortened_from else "satisficing")
    message = (f"task plan: {len(result.plan)} steps ({quality}; planner {s.planner}, "
               f"{s.calls} call{'s' if s.calls != 1 else ''}, "
               f"{s.compile_s + s.solve_s:.2f} s)")
    return TaskPlan(tuple(str(step) for step in result.plan),
                    {"task_only": True, **result.to_json()}, message)
