"""`tasp simulate` end to end (issue #6): the shipped scenarios run and reach their goal,
a tampered trajectory fails its step with the reason, corrupt bundles and untrusted code
are exit 2, perturbed runs re-plan and are deterministic, pictures are written."""

from __future__ import annotations

import json
import sys
import textwrap
from pathlib import Path
from typing import Any

import pytest
from bundles import edit_plan
from sim_helpers import copy_bundle

from tasp_cli.cli import _run
from tasp_cli.simulate.run import simulate
from tasp_cli.simulate.settings import Perturbation, SimulateRequest


def cli(capsys: pytest.CaptureFixture[str], *args: str | Path) -> tuple[int, str, str]:
    capsys.readouterr()
    code = _run([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.slow
def test_spot_succeeds_and_the_board_is_clean(capsys: pytest.CaptureFixture[str],
                                              spot_bundle: Path) -> None:
    code, out, err = cli(capsys, "simulate", spot_bundle, "--format", "json")
    doc = json.loads(out)
    assert code == 0, doc["message"]
    report = doc["data"]
    assert report["status"] == "success"
    assert report["goal"] == {"not dirty(b1)": True}
    assert all(s["status"] == "success" for s in report["steps"])
    erase = next(s for s in report["steps"] if s["skill"] == "Erase")
    assert erase["data"]["coverage"] >= 0.9
    assert 8.0 <= erase["data"]["mean_force"] <= 25.0
    door = [s for s in report["steps"] if s["skill"] in ("OpenDoor", "CloseDoor")]
    assert [s["checks"]["effects"] for s in door] == [{}, {}]   # model states checked apart
    assert "step" not in err or "Traceback" not in err


def test_bimanual_succeeds_and_the_bread_is_buttered(bimanual_bundle: Path) -> None:
    report = simulate(SimulateRequest(bimanual_bundle))
    assert report.success, report.summary()
    assert report.goal == {"buttered(b0)": True}
    spread = next(s for s in report.steps if s.skill == "Spread")
    assert spread.data["coverage_b0"] >= 0.9


def test_a_trajectory_tampered_into_a_wall_fails_that_step(
        capsys: pytest.CaptureFixture[str], spot_bundle: Path, tmp_path: Path) -> None:
    bundle = copy_bundle(spot_bundle, tmp_path / "tampered")

    def into_the_wall(plan: dict[str, Any]) -> None:
        seg = plan["steps"][0]["segments"][0]              # GoTo(p_d1_a): navigate
        assert seg["kind"] == "navigate"
        first, last = seg["points"][0], seg["points"][-1]
        wall = {"positions": [0.0, 1.75, 0.0], "velocities": [0.0] * 3,   # wall_mid_north
                "accelerations": [0.0] * 3, "time_from_start": 1.0}
        last["time_from_start"] = 2.0
        seg["points"] = [first, wall, last]

    edit_plan(bundle, into_the_wall)
    code, out, err = cli(capsys, "simulate", bundle, "--format", "json")
    doc = json.loads(out)
    report = doc["data"]
    assert code == 4 and doc["exit_code"] == 4 and doc["status"] == "refinement_failed"
    assert report["failed_step"] == 1 and "step 1 " in report["message"]
    assert doc["failure"]["kind"] == "execution_failure"
    assert doc["failure"]["details"]["step"] == 1
    assert report["status"] == "execution_failure"
    assert "navigate segment of step 1 (GoTo) collides with wall_mid_north" in report["message"]
    assert "wall_mid_north" in err


def test_corrupt_or_incomplete_bundles_exit_2(capsys: pytest.CaptureFixture[str],
                                              spot_bundle: Path, tmp_path: Path) -> None:
    code, _, err = cli(capsys, "simulate", tmp_path / "nowhere")
    assert code == 2 and "no such bundle directory" in err
    bad = copy_bundle(spot_bundle, tmp_path / "edited")
    (bad / "plan.json").write_text("{ not json")
    code, _, err = cli(capsys, "simulate", bad)
    assert code == 2 and "do not match the hash" in err
    gone = copy_bundle(spot_bundle, tmp_path / "incomplete")
    (gone / "domain.pddl").unlink()
    code, _, err = cli(capsys, "simulate", gone)
    assert code == 2 and "missing file" in err
    wrong = copy_bundle(spot_bundle, tmp_path / "wrong")
    edit_plan(wrong, lambda p: p["steps"][1].update(skill="Fly"))
    code, _, err = cli(capsys, "simulate", wrong)
    assert code == 2 and "'Fly'" in err
    empty = copy_bundle(spot_bundle, tmp_path / "empty")
    edit_plan(empty, lambda p: p["steps"][2].update(segments=[]))
    code, _, err = cli(capsys, "simulate", empty)
    assert code == 2 and "no segments" in err


def test_untrusted_code_needs_trust(capsys: pytest.CaptureFixture[str], monkeypatch:
                                    pytest.MonkeyPatch, bimanual_bundle: Path,
                                    tmp_path: Path) -> None:
    (tmp_path / "my_vendor_grasp.py").write_text(textwrap.dedent("""
        from tasp_cli.skills.motion_planned import pick

        CALLS = []

        def grasp(ctx):
            CALLS.append(ctx.args)
            return pick(ctx)
    """))
    monkeypatch.syspath_prepend(str(tmp_path))
    bundle = copy_bundle(bimanual_bundle, tmp_path / "bundle")
    edit_plan(bundle, lambda p: p["steps"][0]["implementation"].update(
        sim="my_vendor_grasp:grasp"))
    code, _, err = cli(capsys, "simulate", bundle)
    assert code == 2
    assert "my_vendor_grasp:grasp" in err and "--trust" in err
    assert "my_vendor_grasp" not in sys.modules          # refused before any import
    code, out, err = cli(capsys, "simulate", bundle, "--trust", "--format", "json")
    report = json.loads(out)["data"]
    assert code == 0, report["message"]
    assert report["untrusted_code_run"] == ["my_vendor_grasp:grasp"]
    assert "untrusted" in err
    assert sys.modules["my_vendor_grasp"].CALLS == [{"obj": "j0", "hand": "right"}]


@pytest.mark.slow
def test_perturbed_runs_replan_and_are_deterministic(bimanual_bundle: Path) -> None:
    req = SimulateRequest(bimanual_bundle, seed=2,
                          perturbation=Perturbation.from_sigma(0.02))
    first, again = simulate(req).to_json(), simulate(req).to_json()
    assert first["displaced"] and set(first["displaced"]) >= {"j0", "k0", "b0"}
    assert any(s["replanned"] for s in first["steps"])
    for rec in (first, again):
        rec.pop("wall_s")
        for s in rec["steps"]:
            s.pop("wall_s")
    assert first == again


@pytest.mark.slow
def test_record_writes_keyframes_and_a_gif(bimanual_bundle: Path, tmp_path: Path) -> None:
    from PIL import Image

    out = tmp_path / "pictures"
    report = simulate(SimulateRequest(bimanual_bundle, record=out, record_size=(160, 120)))
    assert report.success
    pngs = sorted(out.glob("*.png"))
    index = json.loads((out / "keyframes.json").read_text())
    assert [f["file"] for f in index["frames"]] == [p.name for p in pngs]
    assert len(pngs) + len(index["dropped"]) == 2 * len(report.steps)
    assert pngs[0].name == "000_step_1_before.png"
    with Image.open(pngs[-1]) as img:
        assert img.size == (160, 120)
    with Image.open(out / "run.gif") as gif:   # one frame per keyframe, captioned below
        assert gif.n_frames == len(pngs) and gif.size == (160, 120 + 26)
