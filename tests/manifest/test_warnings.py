"""The warnings channel of ``tasp validate``: findings that leave a file valid (exit 0),
on stderr as ``file:line:col: warning: ...`` and in the JSON diagnostics with severity
"warning". The first: a plain on/off/yes/no, which YAML 1.1 parsers read as a boolean."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from manifest_helpers import spot_variant

REPO = Path(__file__).resolve().parents[2]
DESCRIPTION = ("description: Erase the board; the open door blocks it, so the plan is "
               "non-monotonic.")


@pytest.mark.parametrize("word", ["on", "ON", "Off", "yes", "No"])
def test_plain_truthy_is_a_warning(tasp: Any, tmp_path: Path, word: str) -> None:
    path = spot_variant(tmp_path, DESCRIPTION, f"description: {word}")
    text = tasp("validate", path)
    assert text.code == 0, text.err
    line = next(i for i, s in enumerate(path.read_text().splitlines(), 1)
                if s.startswith("description:"))
    assert f"p.yaml:{line}:14: warning: plain '{word}' is the string '{word}' here" in text.err
    assert "quote it" in text.err and "1 warning" in text.err
    doc = json.loads(tasp("validate", "--format", "json", path).out)
    assert doc["status"] == "ok" and doc["exit_code"] == 0
    [d] = doc["diagnostics"]
    assert d["severity"] == "warning" and d["code"] == "truthy" and d["line"] == line
    assert doc["data"]["warnings"] == 1 and doc["data"]["errors"] == 0


def test_keys_and_list_items_too(tasp: Any, tmp_path: Path) -> None:
    path = spot_variant(tmp_path, "derive: ['on']", "derive: [on]")
    doc = json.loads(tasp("validate", "--format", "json", path).out)
    assert doc["exit_code"] == 0
    assert [(d["code"], d["column"]) for d in doc["diagnostics"]] == [("truthy", 10)]
    manifest = tmp_path / "m.yaml"
    mtext = (REPO / "manifests" / "spot.yaml").read_text().replace("../robots/",
                                                                    f"{REPO}/robots/")
    assert "  'on':\n" in mtext
    manifest.write_text(mtext.replace("  'on':\n", "  on:\n"))
    doc = json.loads(tasp("validate", "--format", "json", manifest).out)
    assert [d["code"] for d in doc["diagnostics"]] == ["truthy"]
    assert doc["diagnostics"][0]["column"] == 3           # the key itself


def test_quoted_or_other_words_are_fine(tasp: Any, tmp_path: Path) -> None:
    for value in ("'on'", '"yes"', "onward", "true", "none"):
        path = spot_variant(tmp_path, DESCRIPTION, f"description: {value}")
        doc = json.loads(tasp("validate", "--format", "json", path).out)
        assert [d for d in doc["diagnostics"] if d["code"] == "truthy"] == [], value


def test_warnings_stand_beside_errors(tasp: Any, tmp_path: Path) -> None:
    path = spot_variant(tmp_path, "derive: ['on']", "derive: [on]\nbogus: 1")
    doc = json.loads(tasp("validate", "--format", "json", path).out)
    assert doc["exit_code"] == 2
    assert sorted(d["severity"] for d in doc["diagnostics"]) == ["error", "warning"]
    assert doc["failure"]["message"] == "1 error found"
