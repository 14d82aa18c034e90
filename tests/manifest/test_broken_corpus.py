"""The broken-file corpus: one defect per file, each paired with its expected diagnostics.

``broken/NAME.yaml`` starts with a ``# Defect:`` line saying what is wrong;
``broken/NAME.expected`` lists ``file:line:col: code: message``, one diagnostic per
line, file names relative to broken/. Broken problems point at the small valid
manifest in fixtures/, so each stays short and shows its one defect.

Regenerate after a deliberate change with ``TASP_UPDATE_GOLDEN=1 pytest
tests/manifest/test_broken_corpus.py``, then read every changed golden: the
location must point at the offending token and the message must be right.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import pytest

BROKEN = Path(__file__).resolve().parent / "broken"
FIXTURES = Path(__file__).resolve().parent / "fixtures"
CASES = sorted(BROKEN.glob("*.yaml"))
UPDATE = os.environ.get("TASP_UPDATE_GOLDEN") == "1"


def _lines(diags: list[dict[str, Any]]) -> list[str]:
    return [f"{d['file']}:{d['line']}:{d['column']}: {d['code']}: {d['message']}" for d in diags]


def test_corpus_is_large_and_paired() -> None:
    goldens = {p.stem for p in BROKEN.glob("*.expected")}
    assert len(CASES) >= 35
    assert {p.stem for p in CASES} == goldens, "every broken file needs its golden and back"
    for case in CASES:
        assert case.read_text().startswith("# Defect: "), f"{case.name}: say what is wrong"


def test_fixtures_are_valid(tasp: Any) -> None:
    """The corpus is only meaningful if what it builds on is valid."""
    outcome = tasp("validate", FIXTURES / "mini.yaml", FIXTURES / "mini_problem.yaml")
    assert outcome.code == 0, outcome.err


@pytest.mark.parametrize("case", CASES, ids=[c.stem for c in CASES])
def test_broken_file(case: Path, tasp: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(BROKEN)  # file names in diagnostics are relative to the cwd
    outcome = tasp("validate", "--format", "json", case.name)
    assert outcome.code == 2, outcome.err
    diags = outcome.diagnostics
    assert diags, "a broken file must report at least one diagnostic"
    for d in diags:
        assert d["line"] >= 1 and d["column"] >= 1, d
        assert d["severity"] in ("error", "warning")
    assert any(d["severity"] == "error" for d in diags), "a broken file has an error"
    got = _lines(diags)
    golden = case.with_suffix(".expected")
    if UPDATE:
        golden.write_text("\n".join(got) + "\n")
    assert got == golden.read_text().splitlines()


@pytest.mark.parametrize("name", ["m_several_errors", "p_unknown_object", "m_yaml_tag"])
def test_text_mode_matches_json(name: str, tasp: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    """Text mode prints the same diagnostics as path:line:col: error: message on stderr."""
    monkeypatch.chdir(BROKEN)
    outcome = tasp("validate", f"{name}.yaml")
    assert outcome.code == 2
    assert outcome.out == ""
    expected = [line.split(": ", 2) for line in (BROKEN / f"{name}.expected").read_text()
                .splitlines()]
    for where, _code, message in expected:
        assert f"{where}: error: {message}" in outcome.err
    assert "Traceback" not in outcome.err
