"""Exit 3 explained: per unreachable goal literal, the first missing precondition and the
hint that applies (a missing ``derive:``, a missing initial fact, a predicate no skill
sets). Real compilation and real Fast Downward (it must say "unsolvable" first).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from task_helpers import DATA

from tasp_cli.cli import _run

REPO = Path(__file__).resolve().parents[2]
KUKA = REPO / "manifests" / "bench" / "kuka_cook.yaml"
MOVE = REPO / "tests" / "data" / "move_block.yaml"


def plan_json(capsys: pytest.CaptureFixture[str], *args: object) -> dict:
    capsys.readouterr()
    assert _run(["plan", "--format", "json", *map(str, args)]) == 3
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "no_task_plan"
    return doc


def _move_variant(tmp_path: Path, problem_edit: dict[str, str],
                  manifest_edit: dict[str, str] | None = None) -> Path:
    """tests/data/move_block.yaml (and its manifest) with textual edits, in tmp_path."""
    manifest = KUKA.read_text().replace("../../robots/", f"{REPO}/robots/")
    for old, new in (manifest_edit or {}).items():
        assert old in manifest
        manifest = manifest.replace(old, new)
    (tmp_path / "m.yaml").write_text(manifest)
    text = MOVE.read_text().replace("../../manifests/bench/kuka_cook.yaml", "m.yaml")
    for old, new in problem_edit.items():
        assert old in text
        text = text.replace(old, new)
    (tmp_path / "p.yaml").write_text(text)
    return tmp_path / "p.yaml"


def test_forgotten_derive_names_the_precondition(capsys: pytest.CaptureFixture[str]) -> None:
    """The issue's case: the eraser's resting place is never stated."""
    problem = DATA / "spot_no_derive.yaml"
    assert _run(["plan", "--task-only", str(problem)]) == 3
    err = capsys.readouterr().err
    assert "'not dirty(b1)' cannot be reached" in err
    assert "it needs 'on(e1, c1)'" in err and "add derive: ['on']" in err
    doc = plan_json(capsys, "--task-only", problem)
    [why] = doc["failure"]["details"]["unreachable"]
    assert why["goal"] == "not dirty(b1)" and why["missing"] == "on(e1, c1)"
    assert why["needed_by"].startswith("Pick(e1, c1")


def test_full_pipeline_explains_too(capsys: pytest.CaptureFixture[str],
                                    tmp_path: Path) -> None:
    doc = plan_json(capsys, DATA / "spot_no_derive.yaml", "-o", tmp_path / "b")
    assert doc["failure"]["details"]["unreachable"][0]["missing"] == "on(e1, c1)"
    assert not (tmp_path / "b").exists()


def test_object_resting_on_nothing(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """'on' is derived, but the block stands beyond the floor: the poses are at fault."""
    p = _move_variant(tmp_path, {"pose: {xyz: [0.0, 0.5, 0.1]}": "pose: {xyz: [2.6, 0.0, 0.1]}"})
    [why] = plan_json(capsys, "--task-only", p)["failure"]["details"]["unreachable"]
    assert why["goal"] == "on(block, tray)" and why["missing"] == "on(block, floor)"
    assert "check the objects' poses" in why["hint"]


def test_predicate_no_skill_sets(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """Place no longer frees the hand and init forgets hand_empty(): nothing provides it."""
    p = _move_variant(tmp_path, {"init:\n  - hand_empty()\n": "init: []\n"},
                      {"      - hand_empty()\n      - on($obj, $dst)": "      - on($obj, $dst)"})
    [why] = plan_json(capsys, "--task-only", p)["failure"]["details"]["unreachable"]
    assert why["missing"] == "hand_empty()" and why["needed_by"] == "Pick(block, floor)"
    assert "no skill's effects set 'hand_empty'" in why["hint"]
    assert "add 'hand_empty()' to the problem's 'init:'" in why["hint"]
