"""tasp plan and tasp inspect through the CLI: exit codes, stdout, atomic bundles."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from refine_helpers import PROBLEMS

from tasp_cli.bundle.writer import sha256
from tasp_cli.cli import _run
from tasp_cli.refine.run import PlanReport

pytestmark = pytest.mark.slow


def test_plan_prints_only_the_bundle_path(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                          ) -> None:
    out = tmp_path / "b"
    assert _run(["plan", str(PROBLEMS / "bimanual_peanut_butter.yaml"), "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.out == f"{out}\n"
    assert "plan: 5 steps" in captured.err
    assert _run(["inspect", str(out), "--format", "json"]) == 0
    report = json.loads(capsys.readouterr().out)["data"]
    assert report["checks"] == {"hashes": "ok", "task_plan": "ok", "limits": "ok",
                                "trajectories": "ok"}
    assert [s["skill"] for s in report["steps"]] == ["Grasp", "Open", "Grasp", "Scoop",
                                                     "Spread"]


def test_interrupted_plan_leaves_no_bundle(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                           ) -> None:
    from tasp_cli.refine import atam

    real = atam.Refiner.refine_step
    calls = {"n": 0}

    def interrupted(self: atam.Refiner, *a: object, **k: object) -> object:
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real(self, *a, **k)  # type: ignore[arg-type]

    monkeypatch.setattr(atam.Refiner, "refine_step", interrupted)
    out = tmp_path / "never"
    assert _run(["plan", str(PROBLEMS / "bimanual_peanut_butter.yaml"), "-o", str(out)]) == 130
    assert list(tmp_path.iterdir()) == []


def _copy(report: PlanReport, tmp: Path) -> Path:
    dst = tmp / "copy"
    shutil.copytree(report.bundle, dst)
    return dst


def _rehash(bundle: Path, rel: str) -> None:
    info = json.loads((bundle / "bundle.json").read_text())
    info["files"][rel] = sha256((bundle / rel).read_bytes())
    (bundle / "bundle.json").write_text(json.dumps(info))


def test_inspect_rejects_a_waypoint_moved_into_a_wall(spot: PlanReport, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    b = _copy(spot, tmp_path)
    plan = json.loads((b / "plan.json").read_text())
    seg = next(s for s in plan["steps"][0]["segments"] if s["kind"] == "navigate")
    names = seg["joint_names"]
    mid = seg["points"][len(seg["points"]) // 2]["positions"]
    mid[names.index("base_x")] = 0.0          # onto the dividing wall at x = 0
    mid[names.index("base_y")] = 1.5
    (b / "plan.json").write_text(json.dumps(plan))
    assert _run(["inspect", str(b)]) == 2      # the hash no longer matches
    assert "do not match the hash" in capsys.readouterr().err
    _rehash(b, "plan.json")                    # a forger who rehashes is caught too
    assert _run(["inspect", str(b)]) == 2
    assert "collides with wall_mid_north" in capsys.readouterr().err


def test_inspect_rejects_a_changed_input(spot: PlanReport, tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    b = _copy(spot, tmp_path)
    problem = next((b / "inputs").rglob("spot_erase_board.yaml"))
    problem.write_text(problem.read_text().replace("dirty(b1)", "dirty(b1)  # edited"))
    assert _run(["inspect", str(b)]) == 2
    err = capsys.readouterr().err
    assert "spot_erase_board.yaml" in err and "hash" in err


def test_storyboard_is_a_png_listed_in_the_bundle(tmp_path: Path) -> None:
    from PIL import Image

    out = tmp_path / "sb"
    assert _run(["plan", str(PROBLEMS / "bimanual_peanut_butter.yaml"), "-o", str(out),
                 "--storyboard"]) == 0
    info = json.loads((out / "bundle.json").read_text())
    assert "storyboard.png" in info["files"]
    with Image.open(out / "storyboard.png") as img:
        assert img.format == "PNG" and img.width >= 320 and img.height >= 240
        assert sum(1 for n in img.convert("L").histogram() if n) > 16   # not a blank


def test_time_limit_exits_5_and_leaves_no_bundle(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "late"
    code = _run(["plan", str(PROBLEMS / "spot_erase_board.yaml"), "-o", str(out),
                 "--time-limit", "0.001"])
    assert code == 5
    assert "time limit" in capsys.readouterr().err
    assert not out.exists()


def test_existing_non_bundle_directory_is_not_replaced(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]
                                                       ) -> None:
    precious = tmp_path / "thesis"
    precious.mkdir()
    (precious / "chapter1.tex").write_text("...")
    assert _run(["plan", str(PROBLEMS / "bimanual_peanut_butter.yaml"), "-o",
                 str(precious)]) == 2
    assert "not a tasp bundle" in capsys.readouterr().err
    assert (precious / "chapter1.tex").read_text() == "..."


def test_anytime_reports_a_cost_curve_and_keeps_the_cheapest(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "any"
    assert _run(["plan", str(PROBLEMS / "bimanual_peanut_butter.yaml"), "-o", str(out),
                 "--anytime", "--format", "json"]) == 0
    summary = json.loads(capsys.readouterr().out)["data"]
    curve = summary["cost_curve"]
    assert len(curve) >= 2
    best = min((c["action_cost"], c["motion_length"]) for c in curve)
    plan = json.loads((out / "plan.json").read_text())
    assert (plan["cost"]["action_cost"], plan["cost"]["motion_length"]) == pytest.approx(best,
                                                                                   abs=1e-4)
    assert [p["step"] for p in summary["statistics"]["per_step"]] == [1, 2, 3, 4, 5]
