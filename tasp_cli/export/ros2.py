"""``tasp export --to ros2``: a ROS 2 bag (MCAP storage) and a YAML file per step.

Why rosbags: it writes ROS 2 messages (CDR, with their definitions) into a rosbag2
folder without a ROS installation, and its type store holds the standard message
types, so the bag plays with ``ros2 bag play`` and reads back with the same library.

What is written (docs/execution.md): per command of the timeline (timeline.py) a
``trajectory_msgs/msg/JointTrajectory`` on ``/<controller>/joint_trajectory``, per
navigation segment a ``nav_msgs/msg/Path`` in the ``map`` frame on ``/tasp/path``,
and per step a ``std_msgs/msg/String`` on ``/tasp/step``. Bag time is the plan's clock
(0 at the plan's start); header stamps of trajectories are zero ("start on receipt",
what a JointTrajectoryController expects), a Path's stamps are its points' times.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from tasp_cli.export.timeline import Command, Timeline

TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"
PATH = "nav_msgs/msg/Path"
STRING = "std_msgs/msg/String"
PATH_TOPIC, STEP_TOPIC, FRAME = "/tasp/path", "/tasp/step", "map"


def nanoseconds(seconds: float) -> int:
    return round(seconds * 1e9)


def duration(seconds: float) -> dict[str, int]:
    ns = nanoseconds(seconds)
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def trajectory_dict(cmd: Command) -> dict[str, Any]:
    """The JointTrajectory as ROS field names and plain values (the YAML's form)."""
    return {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
            "joint_names": list(cmd.joint_names),
            "points": [{"positions": [float(x) for x in q],
                        "velocities": [float(x) for x in v],
                        "accelerations": [float(x) for x in a], "effort": [],
                        "time_from_start": duration(float(t))}
                       for q, v, a, t in zip(cmd.positions, cmd.velocities,
                                             cmd.accelerations, cmd.times, strict=True)]}


def path_dict(cmd: Command, base: tuple[str, ...]) -> dict[str, Any]:
    """A navigation segment as a Path of base poses (x, y, yaw) in the map frame."""
    ix = [cmd.joint_names.index(j) for j in base]
    poses = []
    for q, t in zip(cmd.positions, cmd.times, strict=True):
        x, y, yaw = (float(q[i]) for i in ix)
        poses.append({"header": {"stamp": duration(cmd.start_s + float(t)), "frame_id": FRAME},
                      "pose": {"position": {"x": x, "y": y, "z": 0.0},
                               "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2),
                                               "w": math.cos(yaw / 2)}}})
    return {"header": {"stamp": duration(cmd.start_s), "frame_id": FRAME}, "poses": poses}


def messages(tl: Timeline) -> list[tuple[int, str, str, dict[str, Any]]]:
    """(step, topic, type, message) in bag order."""
    out: list[tuple[int, str, str, dict[str, Any]]] = []
    for step, skill, args, _start, _end in tl.steps:
        out.append((step, STEP_TOPIC, STRING, {"data": f"{step + 1} {skill}({', '.join(args)})"}))
        for cmd in (c for c in tl.commands if c.step == step):
            out.append((step, f"/{cmd.controller}/joint_trajectory", TRAJECTORY,
                        trajectory_dict(cmd)))
            if cmd.kind == "navigate" and tl.base_joints:
                out.append((step, PATH_TOPIC, PATH, path_dict(cmd, tl.base_joints)))
    return out


def _times(tl: Timeline) -> list[float]:
    """Each message's time on the plan clock, in the order of ``messages``."""
    out: list[float] = []
    for step, _skill, _args, start, _end in tl.steps:
        out.append(start)
        for cmd in (c for c in tl.commands if c.step == step):
            out.append(cmd.start_s)
            if cmd.kind == "navigate" and tl.base_joints:
                out.append(cmd.start_s)
    return out


def to_ros(typestore: Any, typename: str, value: Any) -> Any:
    """A plain dict as the type store's message class (recursively)."""
    cls = typestore.types[typename]
    fields = typestore.fielddefs[typename][1]
    kwargs = {}
    for name, (kind, sub) in fields:
        v = value[name]
        kwargs[name] = _field(typestore, kind, sub, v)
    return cls(**kwargs)


def _field(typestore: Any, kind: Any, sub: Any, v: Any) -> Any:
    import numpy as np
    from rosbags.typesys.base import Nodetype

    if kind == Nodetype.NAME:
        return to_ros(typestore, sub, v)
    if kind in (Nodetype.SEQUENCE, Nodetype.ARRAY):
        (ekind, esub), *_ = sub
        if ekind == Nodetype.BASE and esub[0] in ("float64", "float32"):
            return np.array(v, dtype=np.float64 if esub[0] == "float64" else np.float32)
        return [_field(typestore, ekind, esub, x) for x in v]
    return v


def write(tl: Timeline, out: Path) -> dict[str, Any]:
    """The bag under ``out/bag`` and one YAML per step under ``out/steps``."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    msgs = messages(tl)
    stamps = _times(tl)
    bag = out / "bag"
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns: dict[str, Any] = {}
        for (_step, topic, typename, msg), t in zip(msgs, stamps, strict=True):
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, typename, typestore=store)
            data = store.serialize_cdr(to_ros(store, typename, msg), typename)
            writer.write(conns[topic], nanoseconds(t), bytes(data))
    files = [str(p.relative_to(out)) for p in sorted(bag.iterdir())]
    files += _yaml(tl, msgs, stamps, out / "steps")
    return {"files": files, "messages": len(msgs),
            "topics": sorted({topic for _s, topic, _t, _m in msgs})}


def _yaml(tl: Timeline, msgs: list[tuple[int, str, str, dict[str, Any]]],
          stamps: list[float], folder: Path) -> list[str]:
    """Per step, its messages as YAML: each entry's ``message`` is what ``ros2 topic
    pub TOPIC TYPE`` takes (or the goal's ``trajectory`` of a FollowJointTrajectory
    action, ``path`` of Nav2's FollowPath)."""
    from ruamel.yaml import YAML

    yaml = YAML(typ="safe", pure=True)
    yaml.default_flow_style = None
    folder.mkdir(parents=True)
    names = []
    for step, skill, _args, _start, _end in tl.steps:
        entries = [{"topic": topic, "type": typename, "start_s": t, "message": msg}
                   for (s, topic, typename, msg), t in zip(msgs, stamps, strict=True)
                   if s == step]
        name = f"step_{step + 1:02d}_{skill}.yaml"
        with (folder / name).open("w", encoding="utf-8") as fh:
            yaml.dump({"step": step + 1, "skill": skill, "messages": entries}, fh)
        names.append(f"steps/{name}")
    return names
