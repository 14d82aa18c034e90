"""Fast Downward's translator and search run directly, as its driver would run them.

The components must give what the driver gives (the same optimal plan on the shipped
task), the `lama-first` alias must be the installed driver's, and the CPU budget must
stop a search that would run for long (exit 23 -> BUDGET), all with the real build.
"""

from __future__ import annotations

import subprocess
import sys
import time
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


def _blocks(n: int) -> tuple[str, str]:
    """Blocks world with n blocks reversed from one tower: optimal A* takes far longer
    than a second of CPU for n = 14, translation stays quick."""
    domain = """(define (domain bw) (:requirements :strips)
 (:predicates (on ?x ?y) (ontable ?x) (clear ?x) (empty) (holding ?x))
 (:action pickup :parameters (?x) :precondition (and (clear ?x) (ontable ?x) (empty))
  :effect (and (holding ?x) (not (ontable ?x)) (not (clear ?x)) (not (empty))))
 (:action putdown :parameters (?x) :precondition (holding ?x)
  :effect (and (ontable ?x) (clear ?x) (empty) (not (holding ?x))))
 (:action unstack :parameters (?x ?y) :precondition (and (on ?x ?y) (clear ?x) (empty))
  :effect (and (holding ?x) (clear ?y) (not (on ?x ?y)) (not (clear ?x)) (not (empty))))
 (:action stack :parameters (?x ?y) :precondition (and (holding ?x) (clear ?y))
  :effect (and (on ?x ?y) (clear ?x) (empty) (not (holding ?x)) (not (clear ?y)))))"""
    names = [f"b{i}" for i in range(n)]
    init = ["(empty)", f"(clear {names[-1]})", f"(ontable {names[0]})"]
    init += [f"(on {names[i + 1]} {names[i]})" for i in range(n - 1)]
    perm = names[::2] + names[1::2]
    goal = [f"(on {perm[i]} {perm[i + 1]})" for i in range(n - 1)]
    problem = (f"(define (problem p) (:domain bw) (:objects {' '.join(names)}) "
               f"(:init {' '.join(init)}) (:goal (and {' '.join(goal)})))")
    return domain, problem


def test_the_cpu_budget_stops_a_long_search() -> None:
    domain, problem = _blocks(14)
    t0 = time.perf_counter()
    run = solve.run_driver(domain, problem, solve.OPTIMAL, deadline=solve.Deadline(60.0),
                           budget=1.0)
    assert run.outcome is solve.Outcome.BUDGET, run.message
    assert time.perf_counter() - t0 < 20.0
