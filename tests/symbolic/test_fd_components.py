"""Fast Downward's translator and search run directly, as its driver would run them.

The components must give what the driver gives (the same optimal plan on the shipped
task) and the `lama-first` alias must be the installed driver's (the CPU budget and the
deadline are tested in test_solve_direct.py).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from task_helpers import DOOR_BLOCKS_ERASE

from tasp_cli.symbolic import solve
from tasp_cli.symbolic.task import TaskProblem


def test_the_installed_build_has_the_components() -> None:
    assert solve.components() is not None


def test_components_and_driver_give_the_same_optimal_plan(spot: TaskProblem,
                                                          tmp_path: Path) -> None:
    spot.add_fact(DOOR_BLOCKS_ERASE)
    domain, problem = spot.write_pddl(tmp_path)
    run = solve.run_driver(domain.read_text(), problem.read_text(), solve.OPTIMAL,
                           deadline=solve.Deadline(None))
    assert run.outcome is solve.Outcome.SOLVED and run.optimal
    drv = subprocess.run([sys.executable, str(solve.driver_path()), "--plan-file",
                          str(tmp_path / "plan"), str(domain), str(problem),
                          "--search", "astar(lmcut())"], cwd=tmp_path, capture_output=True,
                         text=True)
    assert drv.returncode == 0, drv.stdout[-2000:]
    from tasp_cli.symbolic.pddl import parse_plan

    assert run.plan == parse_plan((tmp_path / "plan").read_text())


def test_lama_first_is_the_drivers_alias() -> None:
    args = solve.search_args(solve.SATISFICING)
    assert args[0] == "--search" and "lazy_greedy" in args[-1]
    shown = subprocess.run([sys.executable, str(solve.driver_path()), "--show-aliases"],
                           capture_output=True, text=True)
    assert "lama-first" in shown.stdout
