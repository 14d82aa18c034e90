"""``tasp init DIR``: a small project that validates, plans and simulates as written,
from the package's own data (so it works after ``pip install``, without a checkout)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tasp_cli.cli import _run
from tasp_cli.data import STARTER, init_project

REPO = Path(__file__).resolve().parents[1]


def test_packaged_robot_is_the_repositorys() -> None:
    """One robot model: the package's copy must not drift from robots/."""
    for rel, src in STARTER.items():
        if rel.startswith("robots/"):
            assert src.read_bytes() == (REPO / rel).read_bytes(), f"cp {REPO / rel} {src}"


def test_init_writes_a_valid_project(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                     ) -> None:
    demo = tmp_path / "demo"
    assert _run(["init", str(demo), "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert sorted(Path(f).relative_to(demo).as_posix() for f in doc["data"]["files"]) == \
        sorted(STARTER)
    assert _run(["validate", str(demo / "manifest.yaml"), str(demo / "problem.yaml")]) == 0
    assert (demo / "tasp.schema.json").read_text() == (REPO / "docs" / "tasp.schema.json"
                                                       ).read_text()


def test_init_never_overwrites(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep me")
    assert _run(["init", str(tmp_path / "mine")]) == 2
    assert "not empty" in capsys.readouterr().err
    assert [p.name for p in (tmp_path / "mine").iterdir()] == ["notes.txt"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no leftovers
    init_project(tmp_path / "empty_ok")                                   # new folder: fine
    (tmp_path / "empty").mkdir()
    init_project(tmp_path / "empty")                                      # empty folder: fine


@pytest.mark.slow
def test_from_a_wheel_in_an_empty_directory(tmp_path: Path) -> None:
    """The issue's check: build the wheel, install it, then in an empty folder
    `tasp init demo && cd demo && tasp plan problem.yaml -o out && tasp simulate out`."""
    wheels, site, work = tmp_path / "wheels", tmp_path / "site", tmp_path / "empty"
    work.mkdir()
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(wheels), str(REPO)], check=True, capture_output=True)
    [wheel] = wheels.glob("tasp-*.whl")
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(site), str(wheel)], check=True, capture_output=True)
    env = {**os.environ, "PYTHONPATH": str(site)}      # ahead of the editable checkout
    tasp = f"{sys.executable} -m tasp_cli.cli"
    where = subprocess.run([sys.executable, "-c", "import tasp_cli; print(tasp_cli.__file__)"],
                           env=env, cwd=work, capture_output=True, text=True, check=True)
    assert where.stdout.startswith(str(site)), where.stdout
    script = (f"{tasp} init demo && cd demo && {tasp} plan problem.yaml -o out && "
              f"{tasp} simulate out")
    run = subprocess.run(["bash", "-c", script], env=env, cwd=work, capture_output=True,
                         text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert "the goal holds" in run.stderr
    assert (work / "demo" / "out" / "plan.json").is_file()
