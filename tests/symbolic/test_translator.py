"""The run's long-lived translator process (symbolic/translator.py).

It must write the SAS task a fresh translator process writes, for one task after
another (the facts learned change the task between calls), come back after it was
killed, and report bad input with the translator's own exit code.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from task_helpers import DOOR_BLOCKS_ERASE

from tasp_cli.symbolic import solve, translator
from tasp_cli.symbolic.task import TaskProblem


@pytest.fixture(autouse=True)
def _fresh_server() -> Iterator[None]:
    translator.shutdown()
    yield
    translator.shutdown()


def _sas(comp: solve.Components, folder: Path, *, process: bool) -> bytes:
    deadline = solve.Deadline(None)
    if process:
        code, out = solve._run(comp.translate_cmd(), str(folder), deadline, None, None)
    else:
        code, out = translator.translate(comp.bin_dir, str(folder), None)
    assert code == 0, out
    return (folder / "output.sas").read_bytes()


def test_the_server_writes_what_a_fresh_translator_writes(spot: TaskProblem,
                                                           tmp_path: Path) -> None:
    comp = solve.components()
    assert comp is not None
    tasks = []
    for k in range(2):                 # the task before and after a learned fact
        if k:
            spot.add_fact(DOOR_BLOCKS_ERASE)
        for who in ("process", "server"):
            d = tmp_path / f"{k}-{who}"
            d.mkdir()
            spot.write_pddl(d)
            tasks.append(_sas(comp, d, process=who == "process"))
    assert tasks[0] == tasks[1] and tasks[2] == tasks[3]
    assert tasks[0] != tasks[2]        # the fact changed the translated task


def test_the_server_comes_back_after_it_died(spot: TaskProblem, tmp_path: Path) -> None:
    comp = solve.components()
    assert comp is not None
    spot.write_pddl(tmp_path)
    first = _sas(comp, tmp_path, process=False)
    server = translator._server
    assert server is not None
    server.kill()
    assert _sas(comp, tmp_path, process=False) == first
    assert translator._server is not server


def test_bad_pddl_is_the_translators_input_error(tmp_path: Path) -> None:
    comp = solve.components()
    assert comp is not None
    (tmp_path / "domain.pddl").write_text("(define (domain d) (:predicates (p))\n")
    (tmp_path / "problem.pddl").write_text("(define (problem q) (:domain d)")
    code, _ = translator.translate(comp.bin_dir, str(tmp_path), None)
    assert code == 31
    run = solve.run_driver("(define (domain d)", "(define", solve.OPTIMAL,
                           deadline=solve.Deadline(None))
    assert run.outcome is solve.Outcome.ERROR and "31" in run.message
