"""``tasp learn-envelope`` end to end on files: the snippet validates against the real
Spot manifest, --merge keeps every other line, bad input exits 2 with where and why."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from demo_helpers import demos

from tasp_cli.cli import _run
from tasp_cli.demos.io import write_demos
from tasp_cli.manifest.files import display_path
from tasp_cli.manifest.load import load_manifest

ROOT = Path(__file__).resolve().parents[2]


def _cli(capsys: pytest.CaptureFixture[str], *args: object) -> tuple[int, str, str]:
    code = _run([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def setup(tmp_path: Path) -> tuple[Path, Path]:
    """A copy of the Spot manifest (with the robots it names) and demonstrations of
    CloseDoor (its parameters door and at) whose envelope is the helpers' known one."""
    (tmp_path / "manifests").mkdir()
    shutil.copyfile(ROOT / "manifests" / "spot.yaml", tmp_path / "manifests" / "spot.yaml")
    shutil.copytree(ROOT / "robots", tmp_path / "robots")
    import numpy as np
    from demo_helpers import demo

    rng = np.random.default_rng(5)
    data = [demo(rng, skill="CloseDoor", args={"door": "b1", "at": "p1"}) for _ in range(40)]
    data += [demo(rng, skill="CloseDoor", args={"door": "b1", "at": "p1"}, success=False,
                  offset=(0.0, 0.03, 0.0)) for _ in range(10)]
    path = tmp_path / "demos.jsonl"
    write_demos(path, data)
    return tmp_path / "manifests" / "spot.yaml", path


def test_snippet_validates_and_merge_keeps_the_rest(capsys: pytest.CaptureFixture[str],
                                                    setup: tuple[Path, Path],
                                                    tmp_path: Path) -> None:
    manifest, path = setup
    before = manifest.read_text()
    snippet = tmp_path / "close.yaml"
    code, out, err = _cli(capsys, "learn-envelope", path, "-m", manifest, "--skill",
                          "CloseDoor", "-o", snippet)
    assert code == 0, err
    assert out == "" and "held out" in err
    text = snippet.read_text()
    assert text.startswith("# learned by tasp learn-envelope from 50 demonstrations")
    assert "\nenvelope:\n  initiation:\n" in text and "changes: [{model: " in text
    assert manifest.read_text() == before              # -o alone leaves the manifest
    code, _, err = _cli(capsys, "learn-envelope", path, "-m", manifest, "--skill",
                        "CloseDoor", "--merge")
    assert code == 0, err
    after = manifest.read_text()
    skill = load_manifest(manifest).model.skills["CloseDoor"]
    assert skill.envelope is not None and skill.envelope.initiation.base is not None
    assert skill.envelope.changes[0].to == "closed"     # kept from the hand-written one
    # every line outside CloseDoor's envelope block is as it was, comments included
    old, new = before.splitlines(), after.splitlines()
    start = old.index("    envelope:", old.index("  CloseDoor:"))
    end = old.index("    tail: {retreat: {direction: [-1.0, 0.0, 0.0], distance: 0.1}, "
                    "then: stow}", start)
    assert new[:start] == old[:start] and new[-(len(old) - end):] == old[end:]
    assert "\n    # learned by tasp learn-envelope" in after
    # merging again replaces the learned block, its comments included
    code, _, err = _cli(capsys, "learn-envelope", path, "-m", manifest, "--skill",
                        "CloseDoor", "--merge", "--coverage", "0.9")
    assert code == 0, err
    again = manifest.read_text()
    assert again.count("# learned by tasp learn-envelope") == 1
    assert "coverage 0.9 " in again and again.splitlines()[:start] == old[:start]


def test_json_report_and_determinism(capsys: pytest.CaptureFixture[str],
                                     setup: tuple[Path, Path]) -> None:
    manifest, path = setup
    runs = [_cli(capsys, "learn-envelope", path, "-m", manifest, "--skill", "CloseDoor")
            for _ in range(2)]
    assert runs[0][0] == 0 and runs[0][1] == runs[1][1]
    code, out, _ = _cli(capsys, "learn-envelope", path, "-m", manifest, "--skill",
                        "CloseDoor", "--format", "json")
    assert code == 0
    doc = json.loads(out)
    assert doc["command"] == "learn-envelope" and doc["exit_code"] == 0
    rep = doc["data"]
    assert rep["demonstrations"] == 50 and rep["tip"]["reference"] == "door"
    assert rep["held_out"]["successes"] == 8 and rep["held_out"]["failures"] == 2


def test_bad_input_exits_2(capsys: pytest.CaptureFixture[str], setup: tuple[Path, Path],
                           tmp_path: Path) -> None:
    manifest, path = setup
    code, _, err = _cli(capsys, "learn-envelope", path, "-m", manifest, "--skill", "CloseDor")
    assert code == 2 and "no skill 'CloseDor' (did you mean 'CloseDoor'?)" in err
    assert f"{display_path(manifest)}:" in err     # as messages show paths
    code, _, err = _cli(capsys, "learn-envelope", path, "-m", manifest, "--skill", "Erase")
    assert code == 2 and "no demonstrations of skill 'Erase' (the files hold CloseDoor)" in err
    code, _, err = _cli(capsys, "learn-envelope", path, "-m", manifest, "--skill", "GoTo")
    assert code == 2 and "navigation skill" in err
    other = tmp_path / "other.jsonl"
    write_demos(other, demos(3, 0))                    # skill Push
    code, _, err = _cli(capsys, "learn-envelope", other, "-m", manifest, "--skill", "Push")
    assert code == 2 and "no skill 'Push'" in err
    wrong = tmp_path / "wrong.jsonl"
    write_demos(wrong, demos(3, 0, seed=1))
    wrong.write_text(wrong.read_text().replace('"skill":"Push"', '"skill":"CloseDoor"'))
    code, _, err = _cli(capsys, "learn-envelope", wrong, "-m", manifest, "--skill",
                        "CloseDoor")
    assert code == 2 and "the skill's parameters are ['at', 'door']" in err
    failed = tmp_path / "failed.jsonl"
    write_demos(failed, [d for d in demos(0, 3)])
    failed.write_text(failed.read_text().replace('"skill":"Push"', '"skill":"CloseDoor"')
                      .replace('"box":"b1","other":"c1",', '"door":"b1",'))
    code, _, err = _cli(capsys, "learn-envelope", failed, "-m", manifest, "--skill",
                        "CloseDoor")
    assert code == 2 and "none of the 3 demonstrations of CloseDoor succeeded" in err
    assert not (tmp_path / "snippet.yaml").exists()
