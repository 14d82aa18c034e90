"""`tasp inspect`'s limit check (refine/limits.py): a planned bundle keeps every joint,
velocity and acceleration limit; a bundle tampered past one fails with exit 2 naming
the step, the joint and the limit. Continuous joints are read as such and continue
across segments."""

from __future__ import annotations

import json
import math
import shutil
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from bundles import edit_plan

from tasp_cli.cli import _run
from tasp_cli.manifest.urdf import read_urdf
from tasp_cli.refine.output import _segment
from tasp_cli.refine.result import SegmentOut

REPO = Path(__file__).resolve().parents[2]


def _inspect(bundle: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, dict[str, Any]]:
    capsys.readouterr()
    code = _run(["inspect", str(bundle), "--no-geometry", "--format", "json"])
    return code, json.loads(capsys.readouterr().out)


def _arm_segment(plan: dict[str, Any]) -> dict[str, Any]:
    return next(seg for st in plan["steps"] for seg in st["segments"]
                if seg["kind"] == "head" and len(seg["points"]) > 2)


def test_a_planned_bundle_keeps_every_limit(kuka_bundle: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    code, doc = _inspect(kuka_bundle, capsys)
    assert code == 0 and doc["data"]["checks"]["limits"] == "ok", doc["data"]["problems"]
    plan = json.loads((kuka_bundle / "plan.json").read_text())
    assert plan["format_version"] == 2
    for st in plan["steps"]:
        for seg in st["segments"]:
            n = len(seg["joint_names"])
            t = [p["time_from_start"] for p in seg["points"]]
            assert t[0] == 0.0 and all(b > a for a, b in pairwise(t))
            assert all(len(p["velocities"]) == n == len(p["accelerations"])
                       for p in seg["points"])


@pytest.mark.parametrize(("change", "says"), [
    ("past_upper", "outside its joint limit"),
    ("velocity", "velocity 11 exceeds its URDF velocity limit 10"),
    ("faster", "mean acceleration to the next point"),
    ("acceleration", "exceeds its manifest acceleration limit"),
    ("time_back", "strictly increasing"),
])
def test_a_tampered_bundle_fails(kuka_bundle: Path, tmp_path: Path, change: str, says: str,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    bundle = tmp_path / "b"
    shutil.copytree(kuka_bundle, bundle)
    urdf = read_urdf(REPO / "robots" / "kuka_iiwa_gripper.urdf")

    def tamper(plan: dict[str, Any]) -> None:
        seg = _arm_segment(plan)
        pts = seg["points"]
        if change == "past_upper":
            j = seg["joint_names"][0]
            pts[1]["positions"][0] = urdf.joints[j].upper + 0.05
        elif change == "velocity":
            pts[1]["velocities"][0] = urdf.joints[seg["joint_names"][0]].velocity + 1
        elif change == "faster":
            for p in pts:
                p["time_from_start"] = round(p["time_from_start"] / 3, 6)
        elif change == "acceleration":
            pts[0]["accelerations"][0] = 50.0
        else:
            pts[2]["time_from_start"] = pts[1]["time_from_start"]

    edit_plan(bundle, tamper)
    code, doc = _inspect(bundle, capsys)
    assert code == 2 and doc["data"]["checks"]["limits"] == "failed"
    assert any(says in p for p in doc["data"]["problems"]), doc["data"]["problems"]
    assert any("step " in p and "segment" in p for p in doc["data"]["problems"])


def test_the_spot_base_yaw_is_continuous() -> None:
    info = read_urdf(REPO / "robots" / "spot_arm.urdf")
    yaw = info.joints["base_yaw"]
    assert yaw.type == "continuous" and yaw.lower == -math.inf and yaw.upper == math.inf


def test_continuous_joints_continue_across_segments() -> None:
    """A segment unwrapped from its own start is shifted by whole turns to start where
    the previous one ended; other joints are untouched."""
    last = {"yaw": 3.1, "x": 1.0}
    q = np.array([[1.0, 3.1 - 2 * math.pi], [1.5, 3.3 - 2 * math.pi]])
    seg = _segment(SegmentOut("navigate", ("x", "yaw"), q, np.array([0.0, 1.0])), last,
                   {"yaw"})
    assert seg.points[0].positions == pytest.approx([1.0, 3.1])
    assert seg.points[1].positions == pytest.approx([1.5, 3.3])
    assert last == pytest.approx({"x": 1.5, "yaw": 3.3})
    assert seg.points[0].velocities == [0.0, 0.0]      # a segment without them: at rest
