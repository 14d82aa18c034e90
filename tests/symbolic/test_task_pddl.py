"""The written PDDL: read back by unified-planning, solved by plain Fast Downward, stable.

Our own PDDL printer and unified-planning's PDDLWriter (fed the Problem that ``to_up``
builds) must describe the same task: both are solved to plans of the same length.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from task_helpers import BIMANUAL, DOOR_BLOCKS_ERASE, SPOT

from tasp_cli.symbolic import solve
from tasp_cli.symbolic.task import TaskProblem


def _reparse_and_solve(domain: Path, problem: Path) -> int:
    from unified_planning.engines import PlanGenerationResultStatus
    from unified_planning.io import PDDLReader

    from tasp_cli.symbolic.pddl import environment

    env = environment()
    parsed = PDDLReader(env).parse_problem(str(domain), str(problem))
    with env.factory.OneshotPlanner(name="fast-downward-opt") as planner:
        result = planner.solve(parsed)
    assert result.status is PlanGenerationResultStatus.SOLVED_OPTIMALLY
    return len(result.plan.actions)


@pytest.mark.parametrize("which", ["spot", "spot+fact", "bimanual"])
def test_written_pddl_reparses_and_solves_to_the_same_length(
        which: str, spot: TaskProblem, bimanual: TaskProblem, tmp_path: Path) -> None:
    tp = bimanual if which == "bimanual" else spot
    if which == "spot+fact":
        tp.add_fact(DOOR_BLOCKS_ERASE)
    ours = tp.solve("fd-opt")
    domain, problem = tp.write_pddl(tmp_path)
    assert _reparse_and_solve(domain, problem) == len(ours.plan)


def test_plain_fast_downward_reads_the_files(spot: TaskProblem, tmp_path: Path) -> None:
    domain, problem = spot.write_pddl(tmp_path)
    run = subprocess.run([sys.executable, str(solve.driver_path()), "--plan-file",
                          str(tmp_path / "plan"), "--alias", "lama-first", str(domain),
                          str(problem)], cwd=tmp_path, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout[-2000:]
    assert "erase b1 e1" in (tmp_path / "plan").read_text()


def test_unified_planning_writer_describes_the_same_task(spot: TaskProblem) -> None:
    from tasp_cli.symbolic.pddl import to_up

    spot.add_fact(DOOR_BLOCKS_ERASE)
    domain, problem = to_up(spot.task).texts()
    run = solve.run_driver(domain, problem, solve.OPTIMAL, deadline=solve.Deadline(None))
    assert run.outcome is solve.Outcome.SOLVED
    assert len(run.plan) == len(spot.solve("fd-opt").plan) == 13


def test_the_encoding_has_no_quantifiers_or_conditional_effects(spot: TaskProblem) -> None:
    spot.add_fact(DOOR_BLOCKS_ERASE)
    text = spot.domain_pddl()
    for word in ("forall", "exists", "when", "or ", ":derived"):
        assert f"({word}" not in text
    assert "(not (state_open d1))" in text


def _compile(seed: str, out: Path, problem: Path) -> str:
    env = {**os.environ, "PYTHONHASHSEED": seed}
    run = subprocess.run([sys.executable, "-m", "tasp_cli.cli", "compile", str(problem), "-o",
                          str(out)], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    return (out / "domain.pddl").read_text() + (out / "problem.pddl").read_text()


@pytest.mark.parametrize("problem", [SPOT, pytest.param(BIMANUAL, marks=pytest.mark.slow)],
                         ids=["spot", "bimanual"])
def test_pddl_is_byte_identical_under_any_hash_seed(problem: Path, tmp_path: Path) -> None:
    assert _compile("1", tmp_path / "a", problem) == _compile("4242", tmp_path / "b", problem)
