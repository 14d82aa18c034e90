"""docs/ci.md's CI script and the pre-commit hook, run for real on the project `tasp init`
writes: the script passes on a working project and fails with the documented message on
a broken one; the hook selects manifests and problems and refuses an invalid file."""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from tasp_cli.data import init_project

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent                  # the venv's `tasp` console script


def _script() -> str:
    text = (REPO / "docs" / "ci.md").read_text()
    block = text.split("<!-- ci-script -->", 1)[1]
    return re.search(r"```sh\n(.*?)```", block, re.S).group(1)


def _run_script(project: Path) -> subprocess.CompletedProcess[str]:
    if shutil.which("jq") is None:
        pytest.skip("the documented script reads JSON with jq, which is not installed")
    (project / "ci.sh").write_text(_script())
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}
    return subprocess.run(["sh", "ci.sh"], cwd=project, env=env, capture_output=True,
                          text=True, timeout=900)


@pytest.mark.slow
def test_script_passes_and_keeps_artifacts(tmp_path: Path) -> None:
    project = tmp_path / "p"
    init_project(project)
    run = _run_script(project)
    assert run.returncode == 0, run.stdout + run.stderr
    art = project / "artifacts"
    assert (art / "problem" / "plan.json").is_file()
    for name in ("validate", "problem.plan", "problem.inspect", "problem.simulate"):
        assert json.loads((art / f"{name}.json").read_text())["status"] == "ok"


@pytest.mark.slow   # the whole script through the planner; its stop on bad input stays default
def test_script_gates_on_no_task_plan(tmp_path: Path) -> None:
    project = tmp_path / "p"
    init_project(project)
    problem = project / "problem.yaml"
    problem.write_text(problem.read_text().replace("derive: ['on']", ""))
    run = _run_script(project)
    assert run.returncode == 1
    assert "problem: no task plan:" in run.stdout
    assert "needs on(b1, floor)" in run.stdout and "derive" in run.stdout


def test_script_stops_on_an_invalid_file(tmp_path: Path) -> None:
    project = tmp_path / "p"
    init_project(project)
    problem = project / "problem.yaml"
    problem.write_text(problem.read_text().replace("type: block", "type: blok"))
    run = _run_script(project)
    assert run.returncode == 2
    assert re.search(r"problem\.yaml:\d+:\d+: error: unknown type 'blok' \(did you mean "
                     r"'block'\?\)", run.stdout)
    assert not (project / "artifacts" / "problem").exists()


def test_pre_commit_hook(tmp_path: Path) -> None:
    [hook] = yaml.safe_load((REPO / ".pre-commit-hooks.yaml").read_text())
    assert hook["id"] == "tasp-validate" and hook["language"] == "python"
    files = re.compile(hook["files"])
    assert files.search("manifests/spot.yaml") and files.search("robot/problems/a.yml")
    assert not files.search(".github/workflows/ci.yml")
    project = tmp_path / "manifests"
    init_project(project)
    entry = [str(BIN / shlex.split(hook["entry"])[0]), *shlex.split(hook["entry"])[1:]]
    ok = subprocess.run([*entry, "manifests/manifest.yaml", "manifests/problem.yaml"],
                        cwd=tmp_path, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    (project / "problem.yaml").write_text("tasp: 1\nname: x\n")
    bad = subprocess.run([*entry, "manifests/problem.yaml"], cwd=tmp_path,
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "manifests/problem.yaml:" in bad.stderr
