"""The first task plan, searched while the geometric layer is still being imported.

Why: a `tasp plan` process spends its first few hundred milliseconds importing the
geometric stack (numpy's users, PyBullet, OMPL, the world and motion modules) and
building the world, and the first Fast Downward call (two short subprocesses, ~0.1 s)
needs none of it. Started in a thread right after the task is compiled, the search
runs on the other core while the main thread imports and builds; the thread only waits
on the subprocesses, so it holds the GIL for microseconds. The result is the same call
`TaskProblem.solve` would make in the loop, so plans and bundles do not change.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Any

from tasp_cli.manifest.load import LoadedProblem


@dataclass
class FirstPlan:
    """A compiled task and its first solve, running or done."""

    task: Any                       # TaskProblem
    compile_s: float
    _thread: threading.Thread | None = None
    _result: Any = None
    _error: BaseException | None = None
    _solve_s: float = 0.0
    _taken: bool = field(default=False)

    def result(self) -> tuple[Any, float]:
        """The SolveResult and the search's own duration (s); re-raises its error."""
        if self._thread is not None:
            self._thread.join()
        self._taken = True
        if self._error is not None:
            raise self._error
        return self._result, self._solve_s

    @property
    def taken(self) -> bool:
        return self._taken


def start(lp: LoadedProblem, time_limit: float | None, *,
          initial_poses: bool, planner: str = "auto") -> FirstPlan:
    """Compile the task and start its first solve in a background thread."""
    from tasp_cli.symbolic.task import TaskProblem

    t0 = time.perf_counter()
    tp = TaskProblem.from_loaded(lp, initial_poses=initial_poses)
    first = FirstPlan(tp, time.perf_counter() - t0)

    def solve() -> None:
        t1 = time.perf_counter()
        try:
            first._result = tp.solve(planner, time_limit=time_limit)
        except BaseException as exc:  # handed to the main thread by result()
            first._error = exc
        first._solve_s = time.perf_counter() - t1

    first._thread = threading.Thread(target=solve, name="tasp-first-task-plan", daemon=True)
    first._thread.start()
    return first
