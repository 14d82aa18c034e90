"""Dependency-directed back-jumps (issue 11, item 2).

pantry_shelf: a tin is picked (eight grasps: four from the top, four from the side)
and put on the board of a low cubby. Only a side grasp fits under the ceiling, and
only the Place finds that out, blocked by fixed geometry (nothing to blame). The Place
read the grasp of the tin, so refinement jumps back to the Pick, which takes another
grasp each time (never one it took before), until one fits. Real Fast Downward, OMPL
and PyBullet.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from refine_helpers import PROBLEMS, plan

PANTRY = PROBLEMS / "pantry_shelf.yaml"


def _check(report_stats: dict, plan_steps: list) -> None:
    assert [s["skill"] for s in plan_steps] == ["Pick", "Place"]
    assert report_stats["task_plans"] == 1 and report_stats["facts"] == 0
    for jump in report_stats["backjump_log"]:
        assert (jump["from"], jump["to"]) == (2, 1)
        assert jump["because"] == "whose choice it read: the grasp of tin (step 1)"


def test_place_under_a_low_shelf_jumps_back_to_the_grasp(tmp_path: Path) -> None:
    report = plan(PANTRY, tmp_path / "pantry", seed=3)
    st = report.summary["statistics"]
    _check(st, report.summary["plan"])
    assert st["backjumps"] == 1


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2, 4, 5, 6, 7])
def test_every_seed_finds_the_side_grasp(tmp_path: Path, seed: int) -> None:
    report = plan(PANTRY, tmp_path / f"pantry{seed}", seed=seed)
    _check(report.summary["statistics"], report.summary["plan"])
