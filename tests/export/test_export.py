"""`tasp export` read back with the libraries that wrote it: the ROS 2 bag (rosbags),
its YAML twin and the Foxglove MCAP (mcap), on problems/bench/kuka_cook.yaml (a fixed
arm with a gripper: attach and detach become gripper commands)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from export_helpers import (
    check_trajectories,
    plan_segments,
    problem_of,
    read_bag,
    read_mcap,
    robot_of,
)

from tasp_cli.cli import _run


@pytest.fixture(scope="module")
def ros2(kuka_bundle: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("export") / "ros2"
    assert _run(["export", str(kuka_bundle), "--to", "ros2", "-o", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def fox(kuka_bundle: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("export") / "fox"
    assert _run(["export", str(kuka_bundle), "--to", "foxglove", "-o", str(out)]) == 0
    return out


def test_the_bag_holds_every_segment_within_limits(ros2: Path, kuka_bundle: Path) -> None:
    bag = read_bag(ros2 / "bag")
    assert (ros2 / "bag" / "metadata.yaml").is_file()
    assert "storage_identifier: mcap" in (ros2 / "bag" / "metadata.yaml").read_text()
    types = {topic: typ for topic, typ, _t, _m in bag}
    assert types["/tasp/step"] == "std_msgs/msg/String"
    assert types["/arm_controller/joint_trajectory"] == "trajectory_msgs/msg/JointTrajectory"
    assert "/tasp/path" not in types                 # a fixed base has no path
    check_trajectories(kuka_bundle, bag)
    plan = json.loads((kuka_bundle / "plan.json").read_text())
    steps = [m.data for topic, _typ, _t, m in bag if topic == "/tasp/step"]
    assert steps == [f"{s['index'] + 1} {s['skill']}({', '.join(s['args'])})"
                     for s in plan["steps"]]


def test_attach_and_detach_are_gripper_commands(ros2: Path, kuka_bundle: Path) -> None:
    """The gripper closes after each attach and opens after each detach, and the arm's
    trajectories carry the gripper joints where the gripper is."""
    robot, _urdf = robot_of(kuka_bundle)
    spec = robot.groups["arm"].gripper
    plan = json.loads((kuka_bundle / "plan.json").read_text())
    changes = [e["kind"] for s in plan["steps"] for e in s["events"]
               if e["kind"] in ("attach", "detach")]
    bag = read_bag(ros2 / "bag")
    grip = [m for topic, _typ, _t, m in bag if topic == "/arm_gripper_controller/joint_trajectory"]
    assert changes and len(grip) == len(changes)
    closed, opened = list(spec.closed), list(spec.open)
    for kind, m in zip(changes, grip, strict=True):
        assert list(m.joint_names) == spec.joints
        assert list(m.points[-1].positions) == (closed if kind == "attach" else opened)
    state = opened
    for topic, _typ, _t, m in bag:
        if topic == "/arm_gripper_controller/joint_trajectory":
            state = list(m.points[-1].positions)
        elif topic == "/arm_controller/joint_trajectory":
            ix = [list(m.joint_names).index(j) for j in spec.joints]
            assert all([p.positions[i] for i in ix] == state for p in m.points)


def test_the_yaml_of_each_step_is_the_bag(ros2: Path, kuka_bundle: Path) -> None:
    from ruamel.yaml import YAML

    yaml = YAML(typ="safe", pure=True)
    files = sorted((ros2 / "steps").glob("step_*.yaml"))
    assert len(files) == len(json.loads((kuka_bundle / "plan.json").read_text())["steps"])
    entries = [e for f in files for e in yaml.load(f.read_text())["messages"]]
    bag = read_bag(ros2 / "bag")
    assert [(e["topic"], e["type"]) for e in entries] == [(t, typ) for t, typ, _s, _m in bag]
    for e, (_topic, typ, stamp, m) in zip(entries, bag, strict=True):
        assert round(e["start_s"] * 1e9) == stamp
        if typ.endswith("JointTrajectory"):
            msg = e["message"]
            assert msg["joint_names"] == list(m.joint_names)
            got = np.array([p["positions"] for p in msg["points"]])
            assert np.max(np.abs(got - np.array([p.positions for p in m.points]))) <= 1e-9
            assert [p["time_from_start"] for p in msg["points"]] == \
                [{"sec": p.time_from_start.sec, "nanosec": p.time_from_start.nanosec}
                 for p in m.points]


def test_foxglove_file_has_joint_states_scene_and_steps(fox: Path, kuka_bundle: Path) -> None:
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    msgs = read_mcap(fox / "plan.mcap")
    kinds = {(topic, schema, enc) for topic, schema, enc, _t, _d in msgs}
    assert kinds == {("/joint_states", "sensor_msgs/msg/JointState", "cdr"),
                     ("/tasp/scene", "foxglove.SceneUpdate", "json"),
                     ("/tasp/steps", "foxglove.Log", "json")}
    times = [t for *_x, t, _d in msgs]
    assert times == sorted(times)
    _robot, urdf = robot_of(kuka_bundle)
    states = [store.deserialize_cdr(d, "sensor_msgs/msg/JointState")
              for topic, *_x, d in msgs if topic == "/joint_states"]
    assert all(list(s.name) == urdf.movable_joints() for s in states)
    # the last state is where the plan ends
    last = plan_segments(kuka_bundle)[-1]
    idx = [list(states[-1].name).index(j) for j in last["joint_names"]]
    assert np.max(np.abs(states[-1].position[idx] - last["points"][-1]["positions"])) <= 1e-9
    plan = json.loads((kuka_bundle / "plan.json").read_text())
    logs = [json.loads(d) for topic, *_x, d in msgs if topic == "/tasp/steps"]
    assert [lg["message"].split(":")[0] for lg in logs] == \
        [f"step {s['index'] + 1}" for s in plan["steps"]]
    scenes = [json.loads(d) for topic, *_x, d in msgs if topic == "/tasp/scene"]
    assert len(scenes) == len(plan["steps"])
    objects = sorted(problem_of(kuka_bundle).model.objects)
    for sc in scenes:
        assert [e["id"] for e in sc["entities"]] == objects
        assert all(e["frame_id"] == "map" and e["cubes"] for e in sc["entities"])
        assert all(min(e["cubes"][0]["size"].values()) >= 0 for e in sc["entities"])


def test_a_folder_that_is_not_empty_is_refused(kuka_bundle: Path, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "keep.txt").write_text("mine")
    code = _run(["export", str(kuka_bundle), "--to", "ros2", "-o", str(tmp_path),
                 "--format", "json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 2 and "not empty" in doc["diagnostics"][0]["message"]
    assert (tmp_path / "keep.txt").read_text() == "mine"


def test_without_the_extra_it_exits_2_with_the_pip_command(kuka_bundle: Path,
                                                           tmp_path: Path) -> None:
    """rosbags blocked from importing (as if not installed): exit 2, the command named."""
    code = ("import sys; sys.modules['rosbags'] = None; from tasp_cli.cli import main; "
            f"sys.argv = ['tasp', 'export', {str(kuka_bundle)!r}, '--to', 'ros2', '-o', "
            f"{str(tmp_path / 'o')!r}]; main()")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 2, r.stderr
    assert "pip install 'tasp[ros]'" in r.stderr and not (tmp_path / "o").exists()
