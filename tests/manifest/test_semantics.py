"""Behaviour of the loader that is not an error message: defaults, reading rules, ordering,
and a problem validating its manifest. The error messages themselves are pinned by the
broken-file corpus (test_broken_corpus.py).
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import pytest

from tasp_cli.errors import InputError
from tasp_cli.manifest.load import load_manifest, load_problem
from tasp_cli.manifest.problem import DEFAULT_MOVABLE_MASS
from tasp_cli.manifest.yamlio import loads

FIXTURES = Path(__file__).resolve().parent / "fixtures"
MINI = (FIXTURES / "mini.yaml").read_text()
MINI_PROBLEM = (FIXTURES / "mini_problem.yaml").read_text()


def _problem(text: str) -> Any:
    return load_problem(loads(text, FIXTURES / "case.yaml"))


def _manifest(text: str) -> Any:
    return load_manifest(loads(text, FIXTURES / "case.yaml"))


def _codes(text: str, *, problem: bool = True) -> list[str]:
    with pytest.raises(InputError) as info:
        _problem(text) if problem else _manifest(text)
    return [d.code for d in info.value.diagnostics]


def test_movable_objects_get_a_default_mass() -> None:
    text = MINI_PROBLEM.replace("    mass: 0.2\n", "")
    objects = _problem(text).model.objects
    assert objects["cup"].mass == DEFAULT_MOVABLE_MASS
    assert objects["table"].mass == 0.0, "fixed objects stay static"


def test_yes_reads_as_true_for_the_default_mass() -> None:
    text = MINI_PROBLEM.replace("    movable: true\n    mass: 0.2\n", "    movable: yes\n", 1)
    cup = _problem(text).model.objects["cup"]
    assert cup.movable and cup.mass == DEFAULT_MOVABLE_MASS


def test_dollar_params_read_as_plain_scalars_in_flow_context() -> None:
    doc = loads("a: {relative_to: $board, list: [$x, ? y]}\n", Path("x.yaml"))
    assert doc.data["a"]["relative_to"] == "$board"
    assert doc.data["a"]["list"][0] == "$x"
    assert doc.data["a"]["list"][1] == {"y": None}  # "? y" stays an explicit key


def test_quoted_literal_in_a_flow_list_is_one_literal() -> None:
    lm = _manifest(MINI)
    pre = [str(lit) for lit in lm.model.skills["Pick"].pre]
    assert pre == ["hand_empty()", "on($obj, $src)"]


def test_diagnostics_come_in_file_order() -> None:
    text = MINI.replace("tip: tip\n", "tip: tipp\n").replace("{to: location}", "{to: locaton}")
    with pytest.raises(InputError) as info:
        _manifest(text)
    lines = [d.location.line for d in info.value.diagnostics if d.location]
    assert len(lines) == 2 and lines == sorted(lines)


def test_termination_frame_is_checked_in_the_target_model(tmp_path: Path) -> None:
    """A termination relative to a frame of the object the skill switches: the 'to' model."""
    shutil.copy(FIXTURES / "mini.urdf", tmp_path / "mini.urdf")
    (tmp_path / "mini.yaml").write_text(MINI.replace(
        "      changes: [{model: $door, from: closed, to: open}]",
        "      termination:\n        tip: {relative_to: $door, frame: stop}\n"
        "      changes: [{model: $door, from: closed, to: open}]"))
    with pytest.raises(InputError) as info:
        load_problem(loads(MINI_PROBLEM, tmp_path / "problem.yaml"))
    [diag] = info.value.diagnostics
    assert diag.code == "missing-frame" and "in static model 'open'" in diag.message
    fixed = MINI_PROBLEM.replace("frames: {handle: {xyz: [0.7, 0.05, 1.0]}}",
                                 "frames: {handle: {xyz: [0.7, 0.05, 1.0]}, stop: {}}")
    loaded = load_problem(loads(fixed, tmp_path / "problem.yaml"))
    assert "stop" in loaded.model.objects["d1"].models["open"].frames


def test_problem_reports_its_broken_manifest(tmp_path: Path, tasp: Any,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    """A problem validates its manifest too, and the error points into the manifest."""
    shutil.copy(FIXTURES / "mini.urdf", tmp_path / "mini.urdf")
    (tmp_path / "mini.yaml").write_text(MINI.replace("tip: tip\n", "tip: tipp\n"))
    (tmp_path / "problem.yaml").write_text(MINI_PROBLEM)
    monkeypatch.chdir(tmp_path)
    outcome = tasp("validate", "--format", "json", "problem.yaml")
    assert outcome.code == 2
    assert [(d["file"], d["code"]) for d in outcome.diagnostics] == [("mini.yaml",
                                                                      "unknown-name")]
    both = tasp("validate", "--format", "json", "mini.yaml", "problem.yaml")
    assert len(both.diagnostics) == 1, "a manifest shared by several files is reported once"


def test_all_errors_of_a_file_in_one_run() -> None:
    text = (MINI_PROBLEM.replace("dirty(b1)]", "dirty(b2)]")
            .replace("configuration: stow", "configuration: stowed")
            .replace("room: lab,", "room: labb,"))
    assert sorted(_codes(text)) == ["unknown-name"] * 3
