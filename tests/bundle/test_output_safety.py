"""`tasp plan -o DIR` never loses a user's file: what may be replaced is decided by the
bundle's own manifest, before any planning, and again when the folders are swapped."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from tasp_cli.bundle import target, writer
from tasp_cli.bundle.format import BundleInfo, Plan
from tasp_cli.bundle.reader import read_bundle
from tasp_cli.cli import _run
from tasp_cli.errors import InputError, describe_mode

REPO = Path(__file__).resolve().parents[2]
KUKA = REPO / "problems" / "bench" / "kuka_cook.yaml"


def _bundle(path: Path, seed: int = 1) -> Path:
    info = BundleInfo(tasp_version="0", problem="p", status="solved", seed=seed)
    plan = Plan(problem="p", robot="r", seed=seed, steps=[])
    return writer.write_bundle(path, info, plan, {"inputs/a.yaml": b"tasp: 1\n"})


def _tree(path: Path) -> dict[str, bytes]:
    return {p.relative_to(path).as_posix(): p.read_bytes()
            for p in sorted(path.rglob("*")) if p.is_file()}


@pytest.fixture
def no_planning(monkeypatch: pytest.MonkeyPatch) -> None:
    """A refusal must come before the problem is even loaded."""
    from tasp_cli.manifest import load

    def fail(*_a: object, **_k: object) -> None:
        raise AssertionError("planning started before the output was checked")

    monkeypatch.setattr(load, "load_problem", fail)


def _plan(out: Path | str, *extra: str) -> int:
    return _run(["plan", str(KUKA), "-o", str(out), *extra])


def test_folder_with_a_file_named_bundle_json_is_not_a_bundle(
        tmp_path: Path, no_planning: None, capsys: pytest.CaptureFixture[str]) -> None:
    b = tmp_path / "B"
    (b / "src").mkdir(parents=True)
    (b / "notes.txt").write_text("keep\n")
    (b / "bundle.json").write_text("{}\n")
    (b / "src" / "main.c").write_text("x\n")
    before = _tree(b)
    for extra in ((), ("--force",)):
        assert _plan(b, *extra) == 2
        err = capsys.readouterr().err
        assert "not a tasp bundle" in err and "notes.txt" in err and "src/main.c" in err
        assert _tree(b) == before


def test_a_fake_manifest_with_the_right_format_name_still_lists_nothing(
        tmp_path: Path, no_planning: None) -> None:
    b = tmp_path / "B"
    b.mkdir()
    (b / "bundle.json").write_text(json.dumps({"format": "tasp-bundle", "format_version": 1,
                                               "files": {"plan.json": "0" * 64}}))
    (b / "plan.json").write_text("mine")
    (b / "thesis.tex").write_text("years of work")
    before = _tree(b)
    assert _plan(b, "--force") == 2    # not listed, and plan.json's hash is wrong
    assert _plan(b) == 2
    assert _tree(b) == before


def test_a_bundle_holding_unlisted_or_edited_files_needs_force(
        tmp_path: Path, no_planning: None, capsys: pytest.CaptureFixture[str]) -> None:
    b = _bundle(tmp_path / "B")
    (b / "my-notes.md").write_text("results of the run\n")
    assert _plan(b) == 2
    assert "my-notes.md" in capsys.readouterr().err
    (b / "my-notes.md").unlink()
    (b / "inputs" / "a.yaml").write_text("edited by hand\n")
    assert _plan(b) == 2
    assert "changed since planning" in capsys.readouterr().err
    assert (b / "inputs" / "a.yaml").read_text() == "edited by hand\n"


@pytest.mark.parametrize("kind", ["file", "symlink", "fifo", "file-parent"])
def test_outputs_that_are_not_folders_are_refused_up_front(
        tmp_path: Path, no_planning: None, kind: str) -> None:
    real = _bundle(tmp_path / "real")
    out = tmp_path / "out"
    if kind == "file":
        out.write_text("data")
    elif kind == "symlink":
        out.symlink_to(real)
    elif kind == "fifo":
        os.mkfifo(out)
    else:
        out.write_text("data")
        out = out / "sub"
    assert _plan(out, "--force") == 2
    assert read_bundle(real).plan.seed == 1


def test_the_working_directory_is_refused_not_crashed(
        tmp_path: Path, no_planning: None, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    b = _bundle(tmp_path / "B")
    monkeypatch.chdir(b / "inputs")
    assert _plan("..") == 2
    monkeypatch.chdir(b)
    assert _plan(".") == 2
    assert "working directory" in capsys.readouterr().err
    assert read_bundle(b).plan.seed == 1


def test_a_clean_bundle_and_an_empty_folder_are_replaced(tmp_path: Path) -> None:
    b = _bundle(tmp_path / "B", seed=1)
    _bundle(b, seed=2)
    assert read_bundle(b).plan.seed == 2
    empty = tmp_path / "E"
    empty.mkdir()
    _bundle(empty, seed=3)
    assert read_bundle(empty).plan.seed == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["B", "E"]   # no debris


def test_force_replaces_a_bundle_with_extra_files(tmp_path: Path) -> None:
    b = _bundle(tmp_path / "B", seed=1)
    (b / "extra.txt").write_text("x")
    with pytest.raises(InputError):
        _bundle(b, seed=2)
    assert (b / "extra.txt").exists()
    info = BundleInfo(tasp_version="0", problem="p", status="solved", seed=2)
    writer.write_bundle(b, info, Plan(problem="p", robot="r", seed=2, steps=[]), {},
                        force=True)
    assert read_bundle(b).plan.seed == 2 and not (b / "extra.txt").exists()


def test_a_file_added_while_planning_ran_is_not_lost(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """The judgement is made again on the old folder after the swap; a late file
    swaps the old folder back."""
    b = _bundle(tmp_path / "B", seed=1)
    real_swap = writer.swap_dirs

    def late_file_then_swap(a: Path, c: Path) -> None:
        if not (c / "late.txt").exists() and (a / "bundle.json").exists():
            (c / "late.txt").write_text("written during the swap")
        real_swap(a, c)

    monkeypatch.setattr(writer, "swap_dirs", late_file_then_swap)
    with pytest.raises(InputError, match=r"late\.txt"):
        _bundle(b, seed=2)
    assert (b / "late.txt").read_text() == "written during the swap"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["B"]


def test_replanning_into_a_real_bundle_through_the_cli(tmp_path: Path) -> None:
    out = tmp_path / "K"
    assert _plan(out) == 0
    assert _plan(out) == 0                       # a bundle's own files only: replaced
    (out / "extra.txt").write_text("mine")
    assert _plan(out) == 2 and (out / "extra.txt").exists()
    assert _plan(out, "--force") == 0
    assert not (out / "extra.txt").exists()
    read_bundle(out)


def test_describe_mode_names_what_a_path_is(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "p")
    assert describe_mode((tmp_path / "p").lstat().st_mode) == "a FIFO (named pipe)"
    assert describe_mode(os.lstat("/dev/null").st_mode) == "a character device"


def test_record_folder_never_replaces_user_files(tmp_path: Path) -> None:
    rec = tmp_path / "rec"
    target.check_record_folder(rec)                       # absent: fine
    rec.mkdir()
    (rec / "000_step_1_before.png").write_bytes(b"old")
    (rec / "run.gif").write_bytes(b"old")
    target.check_record_folder(rec)                       # an earlier recording: fine
    (rec / "holiday.png").write_bytes(b"mine")
    with pytest.raises(InputError, match="holiday"):
        target.check_record_folder(rec)
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError):
        target.check_record_folder(tmp_path / "file")
    (tmp_path / "link").symlink_to(rec)
    with pytest.raises(InputError):
        target.check_record_folder(tmp_path / "link")
