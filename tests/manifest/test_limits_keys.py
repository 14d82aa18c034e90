"""The robot's acceleration limits (`acceleration`, `accelerations`) and the planar
base's yaw: an unknown joint is an error at its key; a revolute yaw is a warning."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[2]


def _spot(tmp_path: Path, robot_extra: str = "", yaw_type: str = "continuous") -> Path:
    urdf = (REPO / "robots" / "spot_arm.urdf").read_text()
    urdf = urdf.replace('<joint name="base_yaw" type="continuous">',
                        f'<joint name="base_yaw" type="{yaw_type}">')
    urdf = urdf.replace('<limit effort="1000" velocity="1"/>',
                        '<limit lower="-3.14159" upper="3.14159" effort="1000" velocity="1"/>')
    (tmp_path / "spot.urdf").write_text(urdf)
    text = (REPO / "manifests" / "spot.yaml").read_text()
    text = text.replace("urdf: ../robots/spot_arm.urdf", "urdf: spot.urdf")
    text = text.replace("  padding: 0.01\n", f"  padding: 0.01\n{robot_extra}", 1)
    path = tmp_path / "m.yaml"
    path.write_text(text.replace("../robots/", f"{REPO}/robots/"))
    return path


def test_acceleration_limits_are_read(tmp_path: Path) -> None:
    from tasp_cli.manifest.load import load_manifest

    path = _spot(tmp_path, "  acceleration: 2.0\n  accelerations: {arm_sh0: 0.5}\n")
    robot = load_manifest(path).model.robot
    assert robot.acceleration_of("arm_sh0") == 0.5 and robot.acceleration_of("arm_el0") == 2.0


def test_an_unknown_joint_is_an_error_at_its_key(tasp: Any, tmp_path: Path) -> None:
    path = _spot(tmp_path, "  accelerations: {arm_sh9: 0.5}\n")
    doc = json.loads(tasp("validate", "--format", "json", path).out)
    assert doc["exit_code"] == 2
    [d] = doc["diagnostics"]
    line = next(i for i, s in enumerate(path.read_text().splitlines(), 1)
                if "accelerations:" in s)
    assert d["code"] == "unknown-name" and d["line"] == line and "arm_sh9" in d["message"]


def test_a_non_positive_limit_is_refused(tasp: Any, tmp_path: Path) -> None:
    doc = json.loads(tasp("validate", "--format", "json",
                          _spot(tmp_path, "  acceleration: 0\n")).out)
    assert doc["exit_code"] == 2 and doc["diagnostics"]


def test_a_revolute_base_yaw_is_a_warning(tasp: Any, tmp_path: Path) -> None:
    doc = json.loads(tasp("validate", "--format", "json", _spot(tmp_path, yaw_type="revolute")).out)
    assert doc["exit_code"] == 0
    assert [(d["code"], d["severity"]) for d in doc["diagnostics"]] == \
        [("base-yaw-revolute", "warning")]
    doc = json.loads(tasp("validate", "--format", "json", _spot(tmp_path)).out)
    assert doc["diagnostics"] == []
