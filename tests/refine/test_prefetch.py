"""The first task plan searched in a thread (refine/prefetch.py) changes nothing but
when the search runs: the same plan and refinement as solving in the loop, errors of
the search reach the caller, and a search that cannot finish is reported as a timeout."""

from __future__ import annotations

from pathlib import Path

import pytest

from tasp_cli.manifest.load import load_problem
from tasp_cli.refine import prefetch
from tasp_cli.refine.atam import refine_problem
from tasp_cli.refine.settings import RefineSettings
from tasp_cli.symbolic.results import SolveStatus

KUKA = Path(__file__).resolve().parents[2] / "problems" / "bench" / "kuka_cook.yaml"


def test_prefetched_and_inline_searches_refine_the_same_plan() -> None:
    lp = load_problem(KUKA)
    settings = RefineSettings(seed=0)
    inline = refine_problem(lp, settings)
    first = prefetch.start(lp, None, initial_poses=settings.learning)
    fetched = refine_problem(lp, settings, None, first)
    assert first.taken
    assert inline.status == fetched.status == "solved"
    assert [str(s) for s in inline.plan] == [str(s) for s in fetched.plan]
    assert inline.cost == fetched.cost
    assert [r.motion_length for r in inline.refinements] == \
        [r.motion_length for r in fetched.refinements]


def test_a_search_out_of_time_is_a_timeout_result() -> None:
    first = prefetch.start(load_problem(KUKA), 0.0, initial_poses=True)
    res, _ = first.result()
    assert res.status is SolveStatus.TIMEOUT


def test_errors_of_the_search_reach_the_caller(monkeypatch: pytest.MonkeyPatch) -> None:
    from tasp_cli.symbolic import task

    def broken(self: object, *a: object, **k: object) -> None:
        raise RuntimeError("planner crashed")

    monkeypatch.setattr(task.TaskProblem, "solve", broken)
    first = prefetch.start(load_problem(KUKA), None, initial_poses=True)
    with pytest.raises(RuntimeError, match="planner crashed"):
        first.result()
