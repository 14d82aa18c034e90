"""Skill code behind a boundary: whatever a trusted skill, classifier or plugin raises
(SystemExit(0) included) is a failed step with its traceback in the report and tasp's
own exit code (4); only the user's own Ctrl-C (a real SIGINT) interrupts the run."""

from __future__ import annotations

import json
import sys
import textwrap
from pathlib import Path

import pytest
from bundles import edit_plan
from sim_helpers import PROBLEMS, copy_bundle, plan

from tasp_cli.cli import _run

SKILLS = textwrap.dedent("""
    import os, signal, time

    class Weird:
        @property
        def success(self):
            raise SystemExit(0)

    def exit_zero(ctx):
        raise SystemExit(0)

    def exit_three(ctx):
        import sys
        sys.exit(3)

    def interrupt(ctx):
        raise KeyboardInterrupt

    def value_error(ctx):
        return {}["missing"]

    def weird_result(ctx):
        return Weird()

    def recursion(ctx):
        return recursion(ctx)

    def user_ctrl_c(ctx):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(5)
""")


@pytest.fixture(scope="module")
def kuka(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return plan(PROBLEMS / "bench" / "kuka_cook.yaml", tmp_path_factory.mktemp("k") / "b")


@pytest.fixture
def crashy(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "code"
    folder.mkdir()
    (folder / "crashy_skills.py").write_text(SKILLS)
    (folder / "crashy_import.py").write_text("raise SystemExit(0)\ndef f(ctx): pass\n")
    monkeypatch.syspath_prepend(str(folder))
    monkeypatch.delitem(sys.modules, "crashy_skills", raising=False)
    return folder


def _bundle(kuka: Path, tmp: Path, sim: str, step: int = 0) -> Path:
    b = copy_bundle(kuka, tmp / "bundle")
    edit_plan(b, lambda p: p["steps"][step]["implementation"].update(sim=sim))
    return b


@pytest.mark.parametrize("fn,kind", [("exit_zero", "SystemExit"), ("exit_three", "SystemExit"),
                                     ("interrupt", "KeyboardInterrupt"),
                                     ("value_error", "KeyError"),
                                     ("weird_result", "SystemExit"),
                                     ("recursion", "RecursionError")])
def test_what_skill_code_raises_is_a_failed_step(
        kuka: Path, tmp_path: Path, crashy: Path, fn: str, kind: str,
        capsys: pytest.CaptureFixture[str]) -> None:
    b = _bundle(kuka, tmp_path, f"crashy_skills:{fn}")
    code = _run(["simulate", str(b), "--trust", "--format", "json"])
    out = capsys.readouterr().out
    assert code == 4
    doc = json.loads(out)
    assert doc["exit_code"] == 4 and doc["command"] == "simulate"
    report = doc["data"]
    step = report["steps"][0]
    assert step["status"] == "execution_failure"
    assert kind in step["reason"] and f"crashy_skills:{fn}" in step["reason"]
    assert "Traceback" in step["traceback"] and "crashy_skills.py" in step["traceback"]
    assert len(report["steps"]) == 1                   # the run stopped at that step


def test_debug_prints_the_traceback(kuka: Path, tmp_path: Path, crashy: Path,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    b = _bundle(kuka, tmp_path, "crashy_skills:value_error")
    assert _run(["--debug", "simulate", str(b), "--trust"]) == 4
    err = capsys.readouterr().err
    assert "Traceback" in err and "KeyError" in err
    assert _run(["simulate", str(b), "--trust"]) == 4
    assert "Traceback" not in capsys.readouterr().err


def test_the_users_ctrl_c_still_interrupts(kuka: Path, tmp_path: Path, crashy: Path) -> None:
    b = _bundle(kuka, tmp_path, "crashy_skills:user_ctrl_c")
    assert _run(["simulate", str(b), "--trust"]) == 130


def test_a_plugin_exiting_at_import_is_an_input_error(
        kuka: Path, tmp_path: Path, crashy: Path, capsys: pytest.CaptureFixture[str]) -> None:
    b = _bundle(kuka, tmp_path, "crashy_import:f")
    assert _run(["simulate", str(b), "--trust"]) == 2
    err = capsys.readouterr().err
    assert "cannot import 'crashy_import'" in err and "SystemExit" in err
