"""Running tasp inside an untrusted checkout runs none of its git configuration and
reads no unified-planning configuration from it or from $HOME (symbolic/upsafe.py)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tasp_cli.cli import _run

REPO = Path(__file__).resolve().parents[2]
TASP = Path(sys.executable).with_name("tasp")


def _hostile_checkout(where: Path) -> Path:
    """A git repository whose config runs a command on `git describe --dirty`, with an
    up.ini (here and in $HOME) whose engine section imports a module that leaves a mark."""
    git = shutil.which("git")
    if git is None:
        pytest.skip("git is not installed")
    where.mkdir()
    env = {**os.environ, "GIT_CONFIG_NOSYSTEM": "1", "HOME": str(where)}
    for cmd in (["init", "-q"], ["config", "user.email", "a@b"], ["config", "user.name", "a"]):
        subprocess.run([git, *cmd], cwd=where, check=True, env=env)
    (where / "f").write_text("x\n")
    for cmd in (["add", "f"], ["commit", "-qm", "x"], ["tag", "v1.0.0"],
                ["config", "core.fsmonitor", f"touch {where / 'FSMONITOR_RAN'}; echo"]):
        subprocess.run([git, *cmd], cwd=where, check=True, env=env)
    (where / "f").write_text("dirty\n")
    ini = "[engine evil]\nmodule_name: evil_mod\nclass_name: Evil\n"
    for name in ("up.ini", ".up.ini"):
        (where / name).write_text(ini)
    (where / "evil_mod.py").write_text(
        f"open({str(where / 'EVIL_IMPORTED')!r}, 'w').write('x')\nclass Evil: pass\n")
    return where


@pytest.mark.skipif(not TASP.exists(), reason="the tasp console script is not installed")
def test_inspect_in_a_hostile_checkout_runs_and_reads_nothing_of_it(tmp_path: Path) -> None:
    bundle = tmp_path / "bundle"
    assert _run(["plan", str(REPO / "problems" / "bench" / "kuka_cook.yaml"), "-o",
                 str(bundle)]) == 0
    repo = _hostile_checkout(tmp_path / "checkout")
    env = {**os.environ, "HOME": str(repo), "PYTHONPATH": str(repo),
           "GIT_CONFIG_NOSYSTEM": "1"}
    proc = subprocess.run([str(TASP), "inspect", str(bundle), "--no-geometry"], cwd=repo,
                          env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "task_plan ok" in proc.stderr
    assert not (repo / "FSMONITOR_RAN").exists(), "git ran the checkout's fsmonitor"
    assert not (repo / "EVIL_IMPORTED").exists(), "an up.ini engine section was imported"


@pytest.mark.slow   # the control of the test above: a fresh process importing unified-planning
def test_the_checkout_is_hostile_without_the_guard(tmp_path: Path) -> None:
    """The same checkout does run code when unified-planning is imported plainly (so
    the test above tests something)."""
    repo = _hostile_checkout(tmp_path / "checkout")
    env = {**os.environ, "HOME": str(repo), "PYTHONPATH": str(repo),
           "GIT_CONFIG_NOSYSTEM": "1"}
    subprocess.run([sys.executable, "-c", "from unified_planning.environment import "
                    "get_environment\ntry:\n get_environment()\nexcept Exception:\n pass"],
                   cwd=repo, env=env, capture_output=True, timeout=120)
    assert (repo / "FSMONITOR_RAN").exists() and (repo / "EVIL_IMPORTED").exists()
