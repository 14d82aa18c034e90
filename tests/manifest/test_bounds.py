"""Numbers and paths that make no sense are refused where they are written.

Every length, size, coordinate and joint value is bounded (docs/manifest.md,
Conventions: bounds), so 1e308 never reaches the planner; a path that is a directory,
a device, a FIFO or a loop of links is called that, not "not found".
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tasp_cli.cli import _run
from tasp_cli.errors import InputError
from tasp_cli.manifest.load import load_manifest, load_problem

REPO = Path(__file__).resolve().parents[2]
SPOT = REPO / "problems" / "spot_erase_board.yaml"
SPOT_M = REPO / "manifests" / "spot.yaml"


def _copy(tmp: Path, src: Path, old: str, new: str, name: str | None = None) -> Path:
    text = src.read_text()
    assert old in text, old
    text = text.replace(old, new, 1)
    rel = "../manifests/spot.yaml"
    if rel in text:
        text = text.replace(rel, os.path.relpath(SPOT_M, tmp))
    text = text.replace("urdf: ../robots/", f"urdf: {os.path.relpath(REPO / 'robots', tmp)}/")
    out = tmp / (name or src.name)
    out.write_text(text)
    return out


PROBLEM_EDITS = {
    "box": ("box: [8.4, 4.8, 0.1]", "box: [1e308, 1e308, 1e308]"),
    "position": ("pose: {xyz: [0.0, 3.05, 1.0]}", "pose: {xyz: [1e308, 3.05, 1.0]}"),
    "base": ("base: [-1.5, 2.0, 0.0]\n  place", "base: [-1.5, 1e308, 0.0]\n  place"),
    "place": ("base: [-2.2, 0.0, 3.1416]", "base: [-2.2, -1e9, 3.1416]"),
    "negative-size": ("box: [8.2, 0.1, 2.0]", "box: [8.2, -0.1, 2.0]"),
}
MANIFEST_EDITS = {
    "configuration": ("stow: {arm: [0.0, -3.1, 3.1, 0.0, 0.0, 0.0]}",
                      "stow: {arm: [0.0, -3.1, 3.1, 1e308, 0.0, 0.0]}"),
    "gripper": ("open: [-1.0]", "open: [-1e300]"),
    "padding": ("  padding: 0.01\n", "  padding: 5000\n"),
}


@pytest.mark.parametrize("case", sorted(PROBLEM_EDITS))
def test_problem_values_beyond_the_bounds_are_located(tmp_path: Path, case: str) -> None:
    path = _copy(tmp_path, SPOT, *PROBLEM_EDITS[case])
    with pytest.raises(InputError) as exc:
        load_problem(path)
    d = exc.value.diagnostics[0]
    assert d.code == "out-of-range", d.format()
    assert d.location is not None and d.location.line >= 1 and d.location.column >= 1


@pytest.mark.parametrize("case", sorted(MANIFEST_EDITS))
def test_manifest_values_beyond_the_bounds_are_located(tmp_path: Path, case: str) -> None:
    path = _copy(tmp_path, SPOT_M, *MANIFEST_EDITS[case])
    with pytest.raises(InputError) as exc:
        load_manifest(path)
    assert exc.value.diagnostics[0].code == "out-of-range", exc.value


def test_plan_names_the_value_instead_of_searching(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    path = _copy(tmp_path, SPOT, *PROBLEM_EDITS["box"])
    assert _run(["plan", str(path), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "at most 1000" in err and "1e+308" in err and f"{path.name}:15:" in err


def _kinds(tmp: Path) -> dict[str, tuple[str, str]]:
    """name -> (path as written, the words the message must contain)"""
    (tmp / "a_dir.urdf").mkdir()
    os.mkfifo(tmp / "pipe.urdf")
    os.symlink(tmp / "loop_b.urdf", tmp / "loop_a.urdf")
    os.symlink(tmp / "loop_a.urdf", tmp / "loop_b.urdf")
    os.symlink(tmp / "nowhere.urdf", tmp / "dangling.urdf")
    return {"directory": (str(tmp / "a_dir.urdf"), "is a directory"),
            "device": ("/dev/zero", "is a character device"),
            "fifo": (str(tmp / "pipe.urdf"), "is a FIFO"),
            "loop": (str(tmp / "loop_a.urdf"), "loop of symbolic links"),
            "dangling": (str(tmp / "dangling.urdf"), "symbolic link to a file that does not")}


@pytest.mark.parametrize("kind", ["directory", "device", "fifo", "loop", "dangling"])
@pytest.mark.parametrize("where", ["urdf", "mesh", "manifest"])
def test_paths_say_what_they_are(tmp_path: Path, kind: str, where: str) -> None:
    written, words = _kinds(tmp_path)[kind]
    if where == "urdf":
        path = _copy(tmp_path, SPOT, "urdf: ../robots/door.urdf", f"urdf: {written}")
    elif where == "mesh":
        path = _copy(tmp_path, SPOT, "shape: {box: [8.2, 0.1, 2.0]}",
                     f"shape: {{mesh: {written}}}")
    else:
        path = _copy(tmp_path, SPOT, "manifest: ../manifests/spot.yaml",
                     f"manifest: {written}")
    with pytest.raises(InputError) as exc:
        load_problem(path)
    messages = [d.message for d in exc.value.diagnostics]
    assert any(words in m for m in messages), messages
    assert not any("not found" in m or "did you mean" in m for m in messages), messages


@pytest.mark.parametrize("style", ["block", "flow", "ruamel"])
def test_values_are_counted_while_parsing(tmp_path: Path, style: str,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """The value cap fires while the file is parsed, at the value past it (so a huge
    file costs what its first values cost), on the fast path and on ruamel's."""
    from tasp_cli.manifest import yamlio, yamlscan

    monkeypatch.setattr(yamlscan, "MAX_VALUES", 2000)
    items = [f"{i:05d}" for i in range(10_000)]
    head = "tasp: 1\nname: x\nitems:"
    if style == "block":
        text = head + "\n" + "".join(f"- {v}\n" for v in items)
    elif style == "flow":
        text = head + " [" + ", ".join(items) + "]\n"
    else:   # a tag-free construct the fast path leaves to ruamel: a quoted flow list
        text = head + " [" + ", ".join(f'"{v}\\t"' for v in items) + "]\n"
    path = tmp_path / "big.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as exc:
        yamlio.load(path)
    d = exc.value.diagnostics[0]
    assert d.code == "too-large" and "more than 2000 values" in d.message
    assert d.location is not None and d.location.line >= 3


@pytest.mark.slow
def test_a_60_mb_list_with_the_cap_raised_is_refused(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "huge.yaml"
    with open(path, "w") as fh:
        fh.write("tasp: 1\nname: x\nitems:\n")
        for start in range(0, 8_000_000, 100_000):
            fh.write("".join(f"- {i:05d}\n" for i in range(start, start + 100_000)))
    assert path.stat().st_size > 60_000_000
    monkeypatch.setenv("TASP_MAX_FILE_BYTES", "100000000")
    assert _run(["validate", str(path)]) == 2


def test_a_manifest_reached_through_a_link_keeps_its_own_folder(tmp_path: Path) -> None:
    """The manifest cache must not hand a problem reached through folder B the manifest
    as first reached through folder A (its relative paths resolve from A, maybe gone)."""
    import shutil

    problem = REPO / "problems" / "bench" / "kuka_cook.yaml"
    found = []
    for name in ("a", "b"):
        root = tmp_path / name
        (root / "problems" / "bench").mkdir(parents=True)
        for folder in ("manifests", "robots"):
            (root / folder).symlink_to(REPO / folder)
        shutil.copy(problem, root / "problems" / "bench" / problem.name)
        lp = load_problem(root / "problems" / "bench" / problem.name)
        found.append(lp.manifest.path)
        if name == "a":
            shutil.rmtree(root)
    assert os.path.normpath(found[1]) == str(tmp_path / "b" / "manifests" / "bench" /
                                             "kuka_cook.yaml")
