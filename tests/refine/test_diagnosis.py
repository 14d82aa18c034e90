"""Giving up with a diagnosis, and never twice with the same budget (issue 11, item 5).

atrium_high_sign: the sign to wipe hangs 3 m up; the task plan exists, but no base
pose in front of the sign brings it within the arm's reach. tasp must end in exit 4
with the reach figures (in text and in --format json), after a bounded number of step
attempts, and never twice with the same budget. Real Fast Downward, OMPL and
PyBullet, through the CLI.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from refine_helpers import PROBLEMS

from tasp_cli.cli import _run

SIGN = PROBLEMS / "atrium_high_sign.yaml"


def test_unreachable_sign_ends_in_exit_4_with_the_reach(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = _run(["plan", str(SIGN), "-o", str(tmp_path / "sign"), "--format", "json"])
    out, err = capsys.readouterr()
    assert code == 4
    assert not (tmp_path / "sign").exists()
    doc = json.loads(out)
    assert doc["status"] == "refinement_failed" and doc["exit_code"] == 4
    f = doc["failure"]["details"]
    assert (f["step"], f["skill"], f["args"]) == (4, "Erase", ["sign", "sponge", "at_sign"])
    d = f["diagnosis"]
    assert d["kind"] == "reach" and d["definite"] is True and d["over"] == "the base region"
    assert d["distance"] > d["reach"] + 1.0           # 3 m up; the arm reaches about 1.2 m
    assert d["target"][2] == pytest.approx(3.0)
    assert d["nearest_reachable"][2] < 2.0
    st = f["statistics"]
    # GoTo, Pick, GoTo, then the Erase fails at once (no sample rounds, no back-jump to
    # the walk); the plan is refined once more only with the grown budget (the learned
    # failure fact leaves no other plan, and facts are retried once without them)
    assert st["task_plans"] <= 2 and st["budget_retries"] <= 1
    assert st["step_attempts"] <= 8 and st["backjumps"] == 0
    assert "reaches at most" in err and "nearest reachable point" in err
