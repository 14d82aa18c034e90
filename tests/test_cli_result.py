"""``--format json``: one result document on stdout for every command and every outcome.

Each case runs a real command (real Fast Downward, OMPL, PyBullet) to one exit code and
validates its stdout against the published result schema (``tasp schema --kind
result``): the document parses, is alone on stdout, names the command, and its
``status`` and ``exit_code`` agree with the process's exit code.
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil
from pathlib import Path
from typing import Any

import pytest
from bundles import edit_plan

from tasp_cli.cli import _run
from tasp_cli.data import schema_file, schema_text

REPO = Path(__file__).resolve().parents[1]
MOVE = REPO / "tests" / "data" / "move_block.yaml"
SPOT = REPO / "problems" / "spot_erase_board.yaml"
UNREACHABLE = REPO / "tests" / "symbolic" / "data" / "spot_unreachable.yaml"
BROKEN = REPO / "tests" / "manifest" / "broken" / "m_several_errors.yaml"
STATUS = {0: "ok", 1: "internal_error", 2: "invalid_input", 3: "no_task_plan",
          4: "refinement_failed", 5: "time_limit"}

jsonschema = pytest.importorskip("jsonschema")
VALIDATOR = jsonschema.Draft202012Validator(json.loads(schema_text("result")))


def result(capsys: pytest.CaptureFixture[str], *args: object) -> tuple[int, dict[str, Any]]:
    """Run tasp in-process; check the one document against the schema and the exit code."""
    capsys.readouterr()
    code = _run([str(a) for a in args])
    out = capsys.readouterr().out
    doc = json.loads(out)                      # exactly one document: trailing text fails
    _check(doc, code)
    return code, doc


def _check(doc: dict[str, Any], code: int) -> None:
    errors = [f"{list(e.absolute_path)}: {e.message}" for e in VALIDATOR.iter_errors(doc)]
    assert errors == [], errors
    assert doc["exit_code"] == code and doc["status"] == STATUS[code]
    assert (doc["failure"] is None) == (code == 0)


@pytest.fixture(scope="module")
def planned(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """The whole pipeline once (exit 0), its document kept for the plan test."""
    out = tmp_path_factory.mktemp("result") / "move"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = _run(["plan", str(MOVE), "-o", str(out), "--format", "json"])
    doc = json.loads(buf.getvalue())
    _check(doc, code)
    assert code == 0
    return out, doc


@pytest.fixture(scope="module")
def bundle(planned: tuple[Path, dict[str, Any]]) -> Path:
    return planned[0]


@pytest.mark.parametrize("kind", ["manifest", "result"])
def test_schema_copies_are_current(kind: str) -> None:
    """The packaged copy (for modelines after pip install) and the docs/ copy."""
    text = schema_text(kind)
    jsonschema.Draft202012Validator.check_schema(json.loads(text))
    docs = REPO / "docs" / schema_file(kind).name
    for copy in (schema_file(kind), docs):
        assert copy.read_text() == text, f"stale: run 'tasp schema --kind {kind} -o {copy}'"


def test_validate(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, doc = result(capsys, "validate", "--format", "json", SPOT)
    assert code == 0 and doc["diagnostics"] == []
    assert doc["data"]["files"][0]["kind"] == "problem"
    code, doc = result(capsys, "validate", "--format", "json", BROKEN, SPOT)
    assert code == 2 and len(doc["diagnostics"]) == 3
    assert [f["ok"] for f in doc["data"]["files"]] == [False, True]
    assert doc["failure"]["message"] == "3 errors found"
    code, doc = result(capsys, "validate", "--format", "json", tmp_path / "missing.yaml")
    assert code == 2 and "no such file" in doc["diagnostics"][0]["message"]


def test_compile(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, doc = result(capsys, "compile", MOVE, "-o", tmp_path, "--format", "json")
    assert code == 0 and Path(doc["data"]["domain"]).is_file()
    code, doc = result(capsys, "compile", BROKEN, "-o", tmp_path / "x", "--format", "json")
    assert code == 2 and doc["diagnostics"] and doc["data"] is None


def test_plan_task_only(capsys: pytest.CaptureFixture[str]) -> None:
    code, doc = result(capsys, "plan", "--task-only", "--format", "json", MOVE)
    assert code == 0 and [s["step"] for s in doc["data"]["plan"]] == [1, 2]
    code, doc = result(capsys, "plan", "--task-only", "--format", "json", UNREACHABLE)
    assert code == 3 and "near(p_f1, c1)" in doc["failure"]["message"]
    code, doc = result(capsys, "plan", "--task-only", "--format", "json",
                       "--time-limit", "0.001", SPOT)
    assert code == 5
    code, doc = result(capsys, "plan", "--task-only", "--format", "json",
                       "--planner", "bogus", MOVE)
    assert code == 2 and "unknown planner 'bogus'" in doc["message"]


def test_plan_full_pipeline(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                            planned: tuple[Path, dict[str, Any]]) -> None:
    out, doc = planned
    assert doc["data"]["bundle"] == str(out) and doc["data"]["task_only"] is False
    assert [s["step"] for s in doc["data"]["plan"]] == [1, 2]
    code, doc = result(capsys, "plan", UNREACHABLE, "-o", tmp_path / "u", "--format", "json")
    assert code == 3 and not (tmp_path / "u").exists()
    code, doc = result(capsys, "plan", BROKEN, "--format", "json")
    assert code == 2 and doc["diagnostics"]
    code, doc = result(capsys, "plan", MOVE, "-o", tmp_path / "t", "--time-limit", "0.001",
                       "--format", "json")
    assert code == 5 and not (tmp_path / "t").exists()


@pytest.mark.slow
def test_plan_refinement_failure(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """A block beyond the fixed arm's reach: exit 4 with the step (1-based) in details."""
    text = MOVE.read_text().replace("box: [2.0, 2.0, 0.1]", "box: [4.0, 4.0, 0.1]")
    text = text.replace("size: [2.0, 2.0]", "size: [4.0, 4.0]")
    text = text.replace("pose: {xyz: [0.0, 0.5, 0.1]}", "pose: {xyz: [1.6, 0.0, 0.1]}")
    far = tmp_path / "far.yaml"
    far.write_text(text.replace("../../manifests", str(REPO / "manifests")))
    code, doc = result(capsys, "plan", far, "-o", tmp_path / "far", "--format", "json")
    assert code == 4
    assert doc["failure"]["details"]["step"] == 1
    assert doc["failure"]["details"]["skill"] == "Pick"


def test_inspect(capsys: pytest.CaptureFixture[str], bundle: Path, tmp_path: Path) -> None:
    code, doc = result(capsys, "inspect", bundle, "--format", "json")
    assert code == 0 and [s["step"] for s in doc["data"]["steps"]] == [1, 2]
    bad = shutil.copytree(bundle, tmp_path / "bad")
    (bad / "plan.pddl").write_text("(pick block floor)\n")
    code, doc = result(capsys, "inspect", bad, "--format", "json", "--no-geometry")
    assert code == 2 and doc["diagnostics"][0]["file"].endswith("plan.pddl")


def test_simulate(capsys: pytest.CaptureFixture[str], bundle: Path, tmp_path: Path) -> None:
    code, doc = result(capsys, "simulate", bundle, "--format", "json")
    assert code == 0 and doc["data"]["failed_step"] is None
    bad = shutil.copytree(bundle, tmp_path / "into_floor")

    def into_floor(plan: dict[str, Any]) -> None:
        head = plan["steps"][1]["segments"][0]["points"]     # step 2's approach
        mid = dict(head[-1], positions=[0.0, 2.6, 0.0, 0.0, 0.0, 0.0, 0.0])  # into the floor
        head.insert(len(head) - 1, mid)

    edit_plan(bad, into_floor)
    code, doc = result(capsys, "simulate", bad, "--format", "json")
    assert code == 4
    assert doc["data"]["failed_step"] == doc["failure"]["details"]["step"] == 2
    assert "step 2 " in doc["message"]
    code, doc = result(capsys, "simulate", tmp_path / "nothing", "--format", "json")
    assert code == 2


def test_view(capsys: pytest.CaptureFixture[str], bundle: Path, tmp_path: Path) -> None:
    """The page is written, self-contained and the same for the same bundle; a report of
    another plan is refused (exit 2). The browser tests are tests/view (slow)."""
    page = tmp_path / "move.html"
    code, doc = result(capsys, "view", bundle, "-o", page, "--format", "json")
    assert code == 0 and doc["data"]["steps"] == 2 and doc["data"]["failed_step"] is None
    html = page.read_text()
    assert doc["data"]["bytes"] == len(html.encode()) and "TASP_THREE" in html
    assert "<script src" not in html and "<link" not in html   # nothing loaded from outside
    first = page.read_bytes()
    assert result(capsys, "view", bundle, "-o", page, "--format", "json")[0] == 0
    assert page.read_bytes() == first
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"command": "simulate", "data": {"steps": [
        {"step": 1, "skill": "Fly", "args": [], "status": "success", "reason": ""}]}}))
    code, doc = result(capsys, "view", bundle, "-o", tmp_path / "x.html", "--report", other,
                       "--format", "json")
    assert code == 2 and doc["diagnostics"][0]["file"] == str(other)
    assert "not the bundle's step 1" in doc["diagnostics"][0]["message"]
    assert not (tmp_path / "x.html").exists()


def test_schema_and_usage_errors(capsys: pytest.CaptureFixture[str]) -> None:
    code, doc = result(capsys, "schema", "--kind", "result", "--format", "json")
    assert code == 0 and doc["data"]["schema"]["$id"].endswith("tasp-result-1.json")
    assert Path(doc["data"]["packaged_file"]).is_file()
    code, doc = result(capsys, "schema", "--kind", "bogus", "--format", "json")
    assert code == 2 and doc["command"] == "schema" and doc["failure"]["kind"] == "usage"
    code, doc = result(capsys, "plan", MOVE, "--seed", "abc", "--format=json")
    assert code == 2 and "--seed" in doc["message"]


def test_internal_error_still_writes_the_document(capsys: pytest.CaptureFixture[str],
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    """A bug (exit 1) is a result too; the stand-in bug is the only fake here."""
    import tasp_cli.manifest.load as load

    def bug(*_: object) -> None:
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(load, "load_any", bug)
    code, doc = result(capsys, "validate", "--format", "json", SPOT)
    assert code == 1 and "ZeroDivisionError" in doc["failure"]["message"]


def test_init(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, doc = result(capsys, "init", tmp_path / "demo", "--format", "json")
    assert code == 0 and doc["data"]["directory"] == str(tmp_path / "demo")
    code, doc = result(capsys, "init", tmp_path / "demo", "--format", "json")
    assert code == 2 and "not empty" in doc["message"]
