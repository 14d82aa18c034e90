"""The Spot bundle end to end (slow: ~5 s to plan): within every limit for `tasp
inspect`, its base yaw continuous, and exported to ROS 2 (with nav_msgs/Path for the
base) and to Foxglove, read back with the libraries that wrote them."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from export_helpers import check_trajectories, plan_segments, read_bag, read_mcap, yaw_of

from tasp_cli.cli import _run

REPO = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def spot(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("spot") / "spot"
    assert _run(["plan", str(REPO / "problems" / "spot_erase_board.yaml"), "-o", str(out)]) == 0
    return out


def test_spot_keeps_its_limits_and_inspects_clean(spot: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    capsys.readouterr()
    assert _run(["inspect", str(spot), "--format", "json"]) == 0
    checks = json.loads(capsys.readouterr().out)["data"]["checks"]
    assert checks == {"hashes": "ok", "task_plan": "ok", "limits": "ok", "trajectories": "ok"}
    # the yaw continues across segments (no jump of a turn between them)
    last = None
    for seg in plan_segments(spot):
        if "base_yaw" in seg["joint_names"]:
            k = seg["joint_names"].index("base_yaw")
            if last is not None:
                assert abs(seg["points"][0]["positions"][k] - last) < 1e-5
            last = seg["points"][-1]["positions"][k]


def test_spot_exports_to_ros2_with_base_paths(spot: Path, tmp_path: Path) -> None:
    assert _run(["export", str(spot), "--to", "ros2", "-o", str(tmp_path / "r")]) == 0
    bag = read_bag(tmp_path / "r" / "bag")
    check_trajectories(spot, bag)
    paths = [m for topic, typ, _t, m in bag if typ == "nav_msgs/msg/Path"]
    navs = [s for s in plan_segments(spot) if s["kind"] == "navigate"]
    assert len(paths) == len(navs) > 0
    for m, seg in zip(paths, navs, strict=True):
        assert m.header.frame_id == "map" and len(m.poses) == len(seg["points"])
        stamps = [p.header.stamp.sec + p.header.stamp.nanosec * 1e-9 for p in m.poses]
        assert stamps == sorted(stamps)
        for pose, pt in zip(m.poses, seg["points"], strict=True):
            x, y, yaw = pt["positions"]
            assert abs(pose.pose.position.x - x) <= 1e-9 and abs(pose.pose.position.y - y) <= 1e-9
            d = yaw_of(pose.pose.orientation) - yaw
            assert abs(math.remainder(d, 2 * math.pi)) <= 1e-9


def test_spot_exports_to_foxglove(spot: Path, tmp_path: Path) -> None:
    assert _run(["export", str(spot), "--to", "foxglove", "-o", str(tmp_path / "f")]) == 0
    msgs = read_mcap(tmp_path / "f" / "plan.mcap")
    times = [t for *_x, t, _d in msgs]
    assert times == sorted(times)
    plan = json.loads((spot / "plan.json").read_text())
    assert sum(1 for m in msgs if m[0] == "/tasp/steps") == len(plan["steps"])
    assert sum(1 for m in msgs if m[0] == "/joint_states") > len(plan["steps"])


def test_spot_bundle_still_simulates(spot: Path, capsys: pytest.CaptureFixture[str]) -> None:
    capsys.readouterr()
    assert _run(["simulate", str(spot), "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "ok"
    assert [s["status"] for s in doc["data"]["steps"]] == ["success"] * len(doc["data"]["steps"])
