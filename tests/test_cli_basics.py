"""The CLI contract of issue #2: version, help, validate's exit codes and output streams,
the JSON Schema (valid, agreeing with the shipped files, its docs/ copy current), the
editor modeline, and what ``tasp validate`` must never import.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import pytest

from tasp_cli import __version__
from tasp_cli.cli import _run

REPO = Path(__file__).resolve().parents[1]
SHIPPED = sorted([*(REPO / "manifests").glob("*.yaml"), *(REPO / "problems").glob("*.yaml")])
FIXTURES = REPO / "tests" / "manifest" / "fixtures"
BROKEN = REPO / "tests" / "manifest" / "broken"
SCHEMA_COPY = REPO / "docs" / "tasp.schema.json"
MODELINE = "# yaml-language-server: $schema=../docs/tasp.schema.json"
JSON_KEYS = {"file", "line", "column", "code", "severity", "message"}
HEAVY = ("unified_planning", "pybullet", "ompl", "trimesh")


def run(capsys: pytest.CaptureFixture[str], *args: str | Path) -> tuple[int, str, str]:
    capsys.readouterr()
    code = _run([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def test_shipped_inputs_exist() -> None:
    assert len([p for p in SHIPPED if p.parent.name == "manifests"]) >= 2
    assert len([p for p in SHIPPED if p.parent.name == "problems"]) >= 2


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "--version")
    assert code == 0
    assert out == f"tasp {__version__}\n"


def test_the_console_script_answers_version_without_typer() -> None:
    # tasp_cli.entry is what `tasp` runs (pyproject's [project.scripts]); the version
    # needs neither typer nor pydantic, so it imports neither
    probe = ("import sys; sys.argv = ['tasp', '--version']; from tasp_cli.entry import main; "
             "main(); sys.stderr.write(' '.join(m for m in ('typer', 'pydantic', 'click') "
             "if m in sys.modules))")
    res = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         cwd=REPO, check=True)
    assert res.stdout == f"tasp {__version__}\n"
    assert res.stderr == ""
    entry = subprocess.run([sys.executable, "-m", "tasp_cli.entry", "validate", "--help"],
                           capture_output=True, text=True, cwd=REPO)
    assert entry.returncode == 0 and "Example" in entry.stdout   # the rest goes to typer


def test_help_lists_commands_with_examples(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "--help")
    assert code == 0
    for command in ("validate", "schema"):
        assert command in out
        sub_code, sub_out, _ = run(capsys, command, "--help")
        assert sub_code == 0
        assert "Example" in sub_out, f"'tasp {command} --help' needs an example"
    assert "Exit codes" in out


def test_validate_shipped_files(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "validate", *SHIPPED)
    assert code == 0, err
    assert out == "", "text mode writes nothing to stdout"
    assert err.count("ok: ") == len(SHIPPED)


def test_validate_shipped_files_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "validate", "--format", "json", *SHIPPED)
    assert code == 0
    # the only warning: the sign mounted out of reach, on purpose (issue 11)
    assert [(Path(d["file"]).name, d["code"], d["severity"])
            for d in json.loads(out)["diagnostics"]] == [
        ("atrium_high_sign.yaml", "near-out-of-reach", "warning")]


def test_validate_broken_exit_code_and_json_shape(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "validate", "--format", "json", BROKEN / "m_several_errors.yaml",
                       *SHIPPED)
    assert code == 2
    diags = [d for d in json.loads(out)["diagnostics"] if d["severity"] != "warning"]
    assert isinstance(diags, list) and len(diags) == 3
    for d in diags:
        assert set(d) == JSON_KEYS
        assert isinstance(d["file"], str) and d["file"].endswith("m_several_errors.yaml")
        assert isinstance(d["line"], int) and d["line"] >= 1
        assert isinstance(d["column"], int) and d["column"] >= 1
        assert d["severity"] == "error"
        assert isinstance(d["code"], str) and isinstance(d["message"], str)


def test_validate_text_mode_keeps_stdout_empty(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "validate", BROKEN / "p_unknown_object.yaml")
    assert code == 2
    assert out == ""
    assert "p_unknown_object.yaml:16:28: error: unknown object 'b2'" in err
    assert "1 error found" in err


def test_validate_reports_every_file(capsys: pytest.CaptureFixture[str]) -> None:
    """One broken file does not hide the errors of the next."""
    files = [BROKEN / "m_unknown_type.yaml", BROKEN / "p_no_goal.yaml"]
    code, out, _ = run(capsys, "validate", "--format", "json", *files)
    assert code == 2
    assert [Path(d["file"]).name for d in json.loads(out)["diagnostics"]] == [f.name
                                                                              for f in files]


def test_validate_usage_errors(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _, _ = run(capsys, "validate")
    assert code == 2
    code, out, err = run(capsys, "validate", tmp_path / "missing.yaml")
    assert code == 2 and out == ""
    assert "no such file" in err and "Traceback" not in err


def test_schema_is_valid_json_schema(capsys: pytest.CaptureFixture[str]) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    code, out, _ = run(capsys, "schema")
    assert code == 0
    schema = json.loads(out)
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"


@pytest.mark.parametrize("path", SHIPPED + sorted(FIXTURES.glob("*.yaml")),
                         ids=lambda p: p.name)
def test_shipped_yaml_satisfies_schema(path: Path) -> None:
    """Editors check files with the schema: it must accept what tasp accepts."""
    jsonschema = pytest.importorskip("jsonschema")
    from tasp_cli.manifest.schema import json_schema
    from tasp_cli.manifest.yamlio import load

    validator = jsonschema.Draft202012Validator(json_schema())
    errors = [f"{list(e.absolute_path)}: {e.message}" for e in
              validator.iter_errors(load(path).data)]
    assert errors == []


@pytest.mark.parametrize("name", ["m_unknown_key", "m_bad_enum", "m_wrong_type", "p_shape_kind",
                                  "m_missing_key", "m_unsafe_ident"])
def test_schema_rejects_schema_errors(name: str) -> None:
    """...and reject what pydantic rejects, for the schema-level defects of the corpus."""
    jsonschema = pytest.importorskip("jsonschema")
    from tasp_cli.manifest.schema import json_schema
    from tasp_cli.manifest.yamlio import load

    validator = jsonschema.Draft202012Validator(json_schema())
    assert not validator.is_valid(load(BROKEN / f"{name}.yaml").data)


def test_schema_copy_in_docs_is_current() -> None:
    from tasp_cli.manifest.schema import json_schema_text

    assert SCHEMA_COPY.read_text() == json_schema_text(), (
        "docs/tasp.schema.json is stale: run `tasp schema -o docs/tasp.schema.json`")


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_shipped_yaml_has_modeline(path: Path) -> None:
    assert path.read_text().splitlines()[0] == MODELINE


def _python(code: str, cwd: Path, env: dict[str, str] | None = None) -> dict[str, Any]:
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=cwd,
                          capture_output=True, text=True, timeout=120,
                          env={**os.environ, **(env or {})})
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_validate_imports_no_heavy_library() -> None:
    """Validation is fast and light: no planner, simulator or mesh library is imported."""
    files = [str(p) for p in SHIPPED]
    result = _python(f"""
        import contextlib, io, json, sys
        from tasp_cli.cli import _run
        with contextlib.redirect_stderr(io.StringIO()):
            code = _run(["validate", *{files!r}])
        heavy = sorted(m for m in sys.modules if m.split(".")[0] in {HEAVY!r})
        print(json.dumps({{"code": code, "heavy": heavy}}))
    """, cwd=REPO)
    assert result == {"code": 0, "heavy": []}


def test_validate_never_imports_sim_entry_points(tmp_path: Path) -> None:
    """A manifest's sim: and classifier: entry points are checked for form only."""
    marker = tmp_path / "imported.txt"
    (tmp_path / "evil_skill.py").write_text(
        f"open({str(marker)!r}, 'w').write('imported')\ndef run():\n    pass\n")
    shutil.copy(FIXTURES / "mini.urdf", tmp_path / "mini.urdf")
    text = (FIXTURES / "mini.yaml").read_text()
    text = text.replace("sim: vendor.doors:open", "sim: evil_skill:run")
    text = text.replace("  dirty: [board]\n", "  dirty: {args: [board], kind: classifier, "
                        "classifier: 'evil_skill:run'}\n")
    assert "evil_skill:run" in text and "classifier: 'evil_skill" in text
    (tmp_path / "evil.yaml").write_text(text)
    result = _python("""
        import contextlib, io, json, sys
        from tasp_cli.cli import _run
        with contextlib.redirect_stderr(io.StringIO()):
            code = _run(["validate", "evil.yaml"])
        print(json.dumps({"code": code, "imported": "evil_skill" in sys.modules}))
    """, cwd=tmp_path, env={"PYTHONPATH": str(tmp_path)})
    assert result == {"code": 0, "imported": False}
    assert not marker.exists()
