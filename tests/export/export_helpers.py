"""Reading back what `tasp export` wrote, with the libraries that wrote it (rosbags,
mcap), and the checks the default and the slow tests share."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from tasp_cli.manifest.load import load_problem
from tasp_cli.manifest.urdf import read_urdf

ACCEL_TOL = 1e-6


def read_bag(bag: Path) -> list[tuple[str, str, int, Any]]:
    """(topic, type, bag time in ns, message) in bag order."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    with Reader(bag) as reader:
        return [(c.topic, c.msgtype, t, store.deserialize_cdr(raw, c.msgtype))
                for c, t, raw in reader.messages()]


def read_mcap(path: Path) -> list[tuple[str, str, str, int, bytes]]:
    """(topic, schema name, message encoding, log time, data) in file order."""
    from mcap.reader import make_reader

    with path.open("rb") as fh:
        return [(ch.topic, sc.name if sc else "", ch.message_encoding, m.log_time, m.data)
                for sc, ch, m in make_reader(fh).iter_messages(log_time_order=False)]


def seconds(d: Any) -> float:
    return d.sec + d.nanosec * 1e-9


def plan_segments(bundle: Path) -> list[dict[str, Any]]:
    plan = json.loads((bundle / "plan.json").read_text())
    return [seg for st in plan["steps"] for seg in st["segments"] if seg["points"]]


def problem_of(bundle: Path) -> Any:
    """The bundle's copy of its problem, loaded."""
    info = json.loads((bundle / "bundle.json").read_text())
    return load_problem(bundle / next(i["path"] for i in info["inputs"]
                                      if i["role"] == "problem"))


def robot_of(bundle: Path) -> tuple[Any, Any]:
    """The bundle's manifest robot and its URDF, read from the bundle's inputs."""
    lp = problem_of(bundle)
    robot = lp.manifest.model.robot
    return robot, read_urdf(lp.manifest.resolve(robot.urdf))


def check_trajectories(bundle: Path, bag: list[tuple[str, str, int, Any]]) -> None:
    """Names, stamps, limits and positions of every JointTrajectory of a bag."""
    robot, urdf = robot_of(bundle)
    trajs = [(topic, t, m) for topic, typ, t, m in bag
             if typ == "trajectory_msgs/msg/JointTrajectory"]
    assert trajs, "no JointTrajectory in the bag"
    stamps = [t for _topic, _typ, t, _m in bag]
    assert stamps == sorted(stamps)
    names = {n for _topic, _t, m in trajs for n in m.joint_names}
    assert names == set(urdf.movable_joints())
    grippers = {j for g in robot.groups.values() if g.gripper for j in g.gripper.joints}
    ends: dict[str, int] = {}
    for topic, t, m in trajs:
        assert topic.endswith("_controller/joint_trajectory")
        times = [seconds(p.time_from_start) for p in m.points]
        assert times[0] == 0.0 and all(b > a for a, b in itertools.pairwise(times))
        assert t >= ends.get(topic, 0)        # a controller's commands never overlap
        ends[topic] = t + round(times[-1] * 1e9)
        for k, j in enumerate(m.joint_names):
            info = urdf.joints[j]
            q = np.array([p.positions[k] for p in m.points])
            v = np.array([p.velocities[k] for p in m.points])
            a = np.array([p.accelerations[k] for p in m.points])
            if info.type != "continuous":
                assert np.all(q >= info.lower - 1e-6) and np.all(q <= info.upper + 1e-6), j
            assert np.all(np.abs(v) <= info.velocity + 1e-6), j
            assert np.all(np.abs(a) <= robot.acceleration_of(j) + ACCEL_TOL), j
    # positions and times round-trip: the arm/base trajectories are plan.json's segments
    moving = [m for topic, _t, m in trajs if "gripper" not in topic]
    segs = plan_segments(bundle)
    assert len(moving) == len(segs)
    for m, seg in zip(moving, segs, strict=True):
        assert list(m.joint_names[:len(seg["joint_names"])]) == seg["joint_names"]
        assert set(m.joint_names[len(seg["joint_names"]):]) <= grippers
        got = np.array([p.positions[:len(seg["joint_names"])] for p in m.points])
        want = np.array([p["positions"] for p in seg["points"]])
        assert np.max(np.abs(got - want)) <= 1e-9
        assert np.allclose([seconds(p.time_from_start) for p in m.points],
                           [p["time_from_start"] for p in seg["points"]], rtol=0, atol=1e-9)


def yaw_of(q: Any) -> float:
    return 2 * math.atan2(q.z, q.w)
