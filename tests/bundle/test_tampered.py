"""Tampered bundles: `tasp inspect` and `tasp simulate` refuse each one with exit 2
before any step runs, and open no file outside the bundle (an audit hook watches)."""

from __future__ import annotations

import json
import os
import shutil
import sys
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from tasp_cli.bundle.writer import sha256
from tasp_cli.cli import _run

REPO = Path(__file__).resolve().parents[2]
KUKA = REPO / "problems" / "bench" / "kuka_cook.yaml"
PROBLEM = "inputs/problems/bench/kuka_cook.yaml"
MANIFEST = "inputs/manifests/bench/kuka_cook.yaml"
URDF = "inputs/robots/kuka_iiwa_gripper.urdf"

_opened: list[str] = []
_recording = threading.Event()


def _hook(event: str, args: tuple[object, ...]) -> None:
    if _recording.is_set() and event == "open" and isinstance(args[0], (str, bytes, Path)):
        _opened.append(os.fsdecode(args[0]))


sys.addaudithook(_hook)   # permanent for the process: it records only while asked to


@pytest.fixture(scope="module")
def planned(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("planned") / "kuka"
    assert _run(["plan", str(KUKA), "-o", str(out)]) == 0
    return out


@pytest.fixture
def bait(tmp_path: Path) -> Path:
    """Files outside the bundle that a tampered bundle points at (real, readable)."""
    folder = tmp_path / "outside"
    folder.mkdir()
    shutil.copy(REPO / "manifests" / "bench" / "kuka_cook.yaml", folder / "m.yaml")
    shutil.copy(REPO / "robots" / "kuka_iiwa_gripper.urdf", folder / "r.urdf")
    (folder / "w.npz").write_bytes(b"PK\x03\x04")
    (folder / "mesh.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (folder / "secret.txt").write_text("secret")
    return folder


def _allowed_outside(path: str) -> bool:
    """Python's own files, tasp's code, shipped data and package metadata (the plugin
    scan reads entry points): not the user's files."""
    if path.startswith("__editable__"):   # the editable install's import hook, no file
        return True
    real = os.path.realpath(path)
    roots = {sys.prefix, sys.base_prefix, str(REPO / "tasp_cli"), str(REPO / "tasp.egg-info"),
             "/usr/lib", "/usr/share",
             "/proc", "/dev", "/sys", "/etc/localtime"}
    return any(real == r or real.startswith(r.rstrip("/") + "/") for r in roots)


@pytest.fixture
def watch() -> Iterator[Callable[[Path], list[str]]]:
    _opened.clear()
    _recording.set()

    def outside(bundle: Path) -> list[str]:
        root = os.path.realpath(bundle)
        return sorted({p for p in _opened if not os.path.realpath(p).startswith(root + "/")
                       and not _allowed_outside(p)})
    yield outside
    _recording.clear()


def _copy(planned: Path, tmp: Path) -> Path:
    dst = tmp / "bundle"
    shutil.copytree(planned, dst)
    return dst


def _edit_json(bundle: Path, rel: str, edit: Callable[[dict], None], rehash: bool) -> None:
    data = json.loads((bundle / rel).read_text())
    edit(data)
    (bundle / rel).write_text(json.dumps(data))
    if rehash:
        _rehash(bundle, rel)


def _rehash(bundle: Path, rel: str) -> None:
    info = json.loads((bundle / "bundle.json").read_text())
    digest = sha256((bundle / rel).read_bytes())
    info["files"][rel] = digest
    for inp in info["inputs"]:
        if inp["path"] == rel:
            inp["sha256"] = digest
    (bundle / "bundle.json").write_text(json.dumps(info))


def _edit_text(bundle: Path, rel: str, old: str, new: str) -> None:
    text = (bundle / rel).read_text()
    assert old in text
    (bundle / rel).write_text(text.replace(old, new, 1))
    _rehash(bundle, rel)


def _input_path(value: str) -> Callable[[dict], None]:
    def edit(info: dict) -> None:
        info["inputs"][0]["path"] = value
    return edit


def _weights(value: str) -> Callable[[dict], None]:
    def edit(plan: dict) -> None:
        plan["steps"][0]["implementation"]["params"]["weights"] = value
    return edit


def _tamper(case: str, b: Path, bait: Path) -> None:
    rel_bait = os.path.relpath(bait, b / "inputs" / "problems" / "bench")
    if case == "input-path-dotdot":
        _edit_json(b, "bundle.json", _input_path("../../etc/passwd"), rehash=False)
    elif case == "input-path-absolute":
        _edit_json(b, "bundle.json", _input_path(str(bait / "secret.txt")), rehash=False)
    elif case == "files-key-dotdot":
        _edit_json(b, "bundle.json", lambda d: d["files"].update(
            {"../outside/secret.txt": sha256(b"secret")}), rehash=False)
    elif case == "plan-dotdot-argument":
        _edit_json(b, "plan.json", lambda d: d["steps"][0]["args"].__setitem__(
            0, "../../celery"), rehash=True)
    elif case == "plan-weights-absolute":
        _edit_json(b, "plan.json", _weights(str(bait / "w.npz")), rehash=True)
    elif case == "plan-weights-outside":
        _edit_json(b, "plan.json", _weights(f"{rel_bait}/w.npz"), rehash=True)
    elif case == "unlisted-file":
        (b / "inputs" / "extra.yaml").write_text("tasp: 1\n")
    elif case == "symlink-listed":
        (b / "domain.pddl").unlink()
        (b / "domain.pddl").symlink_to(bait / "secret.txt")
    elif case == "symlink-folder":
        (b / "inputs" / "link").symlink_to(bait, target_is_directory=True)
    elif case == "fifo":
        os.mkfifo(b / "inputs" / "pipe")
    elif case == "manifest-outside":
        _edit_text(b, PROBLEM, "manifest: ../../manifests/bench/kuka_cook.yaml",
                   f"manifest: {rel_bait}/m.yaml")
    elif case == "urdf-outside":
        rel = os.path.relpath(bait, b / "inputs" / "manifests" / "bench")
        _edit_text(b, MANIFEST, "urdf: ../../robots/kuka_iiwa_gripper.urdf",
                   f"urdf: {rel}/r.urdf")
    elif case == "manifest-weights-outside":
        rel = os.path.relpath(bait, b / "inputs" / "manifests" / "bench")
        _edit_text(b, MANIFEST, "      sim: tasp_cli.skills.motion_planned:pick\n",
                   "      sim: tasp_cli.skills.motion_planned:pick\n"
                   f"      params: {{weights: {rel}/w.npz}}\n")
    elif case == "mesh-outside":
        _edit_text(b, PROBLEM, "shape: {box: [0.06, 0.06, 0.2], color: [0.8, 0.2, 0.5, 1]}",
                   f"shape: {{mesh: {rel_bait}/mesh.obj}}")
    elif case == "urdf-names-mesh-outside":
        _edit_text(b, URDF, "<geometry>", f'<geometry><mesh filename="{bait}/mesh.obj"/>')
    elif case == "hash-input":
        with open(b / URDF, "a") as fh:
            fh.write("<!-- edited -->\n")
    elif case == "hash-plan":
        _edit_json(b, "plan.json", lambda d: d.update(seed=99), rehash=False)
    else:
        raise AssertionError(case)


CASES = ["input-path-dotdot", "input-path-absolute", "files-key-dotdot",
         "plan-dotdot-argument", "plan-weights-absolute", "plan-weights-outside",
         "unlisted-file", "symlink-listed", "symlink-folder", "fifo", "manifest-outside",
         "urdf-outside", "manifest-weights-outside", "mesh-outside", "urdf-names-mesh-outside",
         "hash-input", "hash-plan"]


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("command", ["inspect", "simulate"])
def test_tampered_bundle_is_refused_before_any_step(
        planned: Path, tmp_path: Path, bait: Path, case: str, command: str,
        watch: Callable[[Path], list[str]], capsys: pytest.CaptureFixture[str]) -> None:
    b = _copy(planned, tmp_path)
    _tamper(case, b, bait)
    capsys.readouterr()
    _opened.clear()
    code = _run([command, str(b), "--trust"] if command == "simulate" else [command, str(b)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "error" in err
    assert " 1. " not in err and "step 1/" not in err    # no step ran or was summarised
    assert watch(b) == [], "opened outside the bundle"


def test_the_untampered_copy_passes(planned: Path, tmp_path: Path,
                                    watch: Callable[[Path], list[str]]) -> None:
    b = _copy(planned, tmp_path)
    _opened.clear()
    assert _run(["inspect", str(b)]) == 0
    assert watch(b) == [], watch(b)
