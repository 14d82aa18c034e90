"""docs/manifest.md agrees with the code: its reference is generated from the models and
current, it names every key and every diagnostic code, and its worked example validates
(and fails, as shown, when its frame is misnamed).
"""

from __future__ import annotations

import importlib.util
import re
import shutil
import sys
from pathlib import Path
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[2]
DOC = REPO / "docs" / "manifest.md"
HERE = Path(__file__).resolve().parent


def _generator() -> Any:
    path = REPO / "scripts" / "gen_manifest_reference.py"
    spec = importlib.util.spec_from_file_location("gen_manifest_reference", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_reference_section_is_current() -> None:
    gen = _generator()
    text = DOC.read_text()
    assert gen.BEGIN in text and gen.END in text
    assert gen.updated(text) == text, (
        "docs/manifest.md is stale: run python scripts/gen_manifest_reference.py")


def test_every_key_of_every_model_is_documented() -> None:
    text = DOC.read_text()
    for model in _generator().models():
        assert f"### {model.__name__}" in text
        for name, field in model.model_fields.items():
            assert f"| `{field.alias or name}` |" in text, f"{model.__name__}.{name}"
            assert field.description, f"{model.__name__}.{name} needs a description"


def _doc_codes() -> set[str]:
    section = DOC.read_text().split("## What validation checks", 1)[1].split("\n## ", 1)[0]
    return {code for row in section.splitlines() if row.startswith("| `")
            for code in re.findall(r"`([a-z0-9-]+)`", row.split(" | ")[0])}


def test_every_diagnostic_code_is_documented() -> None:
    from test_hostile import CASES  # type: ignore[import-not-found]

    produced = {line.split(": ", 2)[1] for golden in (HERE / "broken").glob("*.expected")
                for line in golden.read_text().splitlines()}
    produced |= {case[1] for case in CASES.values()}
    documented = _doc_codes()
    assert produced - documented == set(), "document these codes in docs/manifest.md"
    source = "".join(p.read_text() for p in (REPO / "tasp_cli" / "manifest").glob("*.py"))
    assert {c for c in documented if f'"{c}"' not in source} == set(), "codes nothing emits"


def _examples() -> dict[str, str]:
    text = DOC.read_text()
    return {m.group(1): m.group(2) for m in
            re.finditer(r"<!-- example: (\S+) -->\n```yaml\n(.*?)```", text, re.S)}


@pytest.fixture
def example_tree(tmp_path: Path) -> Path:
    """The worked example laid out as in the repository: manifests/, problems/, robots/."""
    examples = _examples()
    assert set(examples) == {"manifests/wipe.yaml", "problems/wipe_table.yaml"}
    for rel, text in examples.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    (tmp_path / "robots").mkdir()
    shutil.copy(REPO / "robots" / "spot_arm.urdf", tmp_path / "robots")
    return tmp_path


def test_worked_example_validates(example_tree: Path, tasp: Any,
                                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(example_tree)
    outcome = tasp("validate", "manifests/wipe.yaml", "problems/wipe_table.yaml")
    assert outcome.code == 0, outcome.err


def test_worked_example_error_is_as_shown(example_tree: Path, tasp: Any,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    text = DOC.read_text()
    shown = re.search(r"<!-- example-error: (\S+) -> (\S+) -->\n```\n(.*?)```", text, re.S)
    assert shown is not None
    old, new, message = shown.group(1), shown.group(2), " ".join(shown.group(3).split())
    problem = example_tree / "problems" / "wipe_table.yaml"
    problem.write_text(problem.read_text().replace(f"{old}:", f"{new}:"))
    monkeypatch.chdir(example_tree)
    outcome = tasp("validate", "problems/wipe_table.yaml")
    assert outcome.code == 2
    assert message in " ".join(outcome.err.split())
