"""``tasp export --to foxglove``: one MCAP file to open in Foxglove.

Channels (docs/execution.md):
- ``/joint_states``: ``sensor_msgs/msg/JointState`` (CDR) of every movable joint,
  sampled every ``SAMPLE_S`` along the plan's clock and at every trajectory point,
  by the cubic Hermite interpolation that reproduces the timed profiles;
- ``/tasp/scene``: ``foxglove.SceneUpdate`` (JSON) at every step's start: each object
  as the box of its bounds in the world (``map``) frame, where the plan has it then;
- ``/tasp/steps``: ``foxglove.Log`` (JSON) at every step's start, naming the step.

Why the mcap library with rosbags' serializer: Foxglove reads ROS 2 messages and its
own JSON schemas from one file, and no single writer does both; rosbags gives the CDR
bytes and the message definitions, mcap the file.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from tasp_cli.export.ros2 import duration, nanoseconds, to_ros
from tasp_cli.export.timeline import Timeline, state_at

SAMPLE_S = 0.05
FILE = "plan.mcap"
JOINT_STATE = "sensor_msgs/msg/JointState"
_TIME = {"type": "object", "properties": {"sec": {"type": "integer", "minimum": 0},
                                          "nsec": {"type": "integer", "minimum": 0}}}
_VEC = {"type": "object", "properties": {k: {"type": "number"} for k in "xyz"}}
_POSE = {"type": "object", "properties": {
    "position": _VEC,
    "orientation": {"type": "object", "properties": {k: {"type": "number"} for k in "xyzw"}}}}
_CUBE = {"type": "object", "properties": {"pose": _POSE, "size": _VEC, "color": {
    "type": "object", "properties": {k: {"type": "number"} for k in "rgba"}}}}
#: the fields tasp writes of Foxglove's schemas (github.com/foxglove/schemas, jsonschema)
SCENE_SCHEMA = {"title": "foxglove.SceneUpdate", "type": "object", "properties": {
    "deletions": {"type": "array"},
    "entities": {"type": "array", "items": {"type": "object", "properties": {
        "timestamp": _TIME, "frame_id": {"type": "string"}, "id": {"type": "string"},
        "lifetime": _TIME, "frame_locked": {"type": "boolean"},
        "metadata": {"type": "array"}, "cubes": {"type": "array", "items": _CUBE}}}}}}
LOG_SCHEMA = {"title": "foxglove.Log", "type": "object", "properties": {
    "timestamp": _TIME, "level": {"type": "integer"}, "message": {"type": "string"},
    "name": {"type": "string"}, "file": {"type": "string"}, "line": {"type": "integer"}}}
GREY = {"r": 0.6, "g": 0.6, "b": 0.65, "a": 0.8}


def _time(seconds: float) -> dict[str, int]:
    d = duration(seconds)
    return {"sec": d["sec"], "nsec": d["nanosec"]}


def joint_states(tl: Timeline) -> list[tuple[float, list[str], np.ndarray]]:
    """(time, names, positions) of every movable joint along the plan."""
    names = list(tl.movable)
    state = np.array([tl.start.get(n, 0.0) for n in names])
    index = {n: i for i, n in enumerate(names)}
    out = [(0.0, names, state.copy())]
    for cmd in tl.commands:
        ix = [index[j] for j in cmd.joint_names]
        end = float(cmd.times[-1])
        ts = sorted({*np.arange(SAMPLE_S, end, SAMPLE_S).round(9).tolist(),
                     *cmd.times.tolist()} - {0.0}) if end > 0 else []
        for t in ts:
            state[ix] = state_at(cmd, t)
            out.append((cmd.start_s + t, names, state.copy()))
        if not ts:
            state[ix] = cmd.positions[-1]
    return out


def scene_updates(tl: Timeline, b: Any, lp: Any) -> list[tuple[float, dict[str, Any]]]:
    """The objects' boxes at every step's start, replaying the plan in a fresh world."""
    from tasp_cli.world.scene import World

    out = []
    with World.from_problem(lp) as w:
        for (step, _skill, _args, start, _end), st in zip(tl.steps, b.plan.steps, strict=True):
            entities = []
            for name in sorted(w.object_names()):
                lo, hi = (np.asarray(x, dtype=float) for x in w.aabb(name))
                c, size = (lo + hi) / 2, hi - lo
                entities.append({
                    "timestamp": _time(start), "frame_id": "map", "id": name,
                    "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": False,
                    "metadata": [{"key": "step", "value": str(step + 1)}],
                    "cubes": [{"pose": {"position": dict(zip("xyz", c.tolist(), strict=True)),
                                        "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}},
                               "size": dict(zip("xyz", size.tolist(), strict=True)),
                               "color": GREY}]})
            out.append((start, {"deletions": [], "entities": entities}))
            _replay(w, st)
    return out


def _replay(w: Any, st: Any) -> None:
    """Move the world through one step: segment ends, then the events after them."""
    for k in range(-1, len(st.segments)):
        if k >= 0 and st.segments[k].points:
            w.set_positions(st.segments[k].joint_names, st.segments[k].points[-1].positions)
        for ev in st.events:
            if ev.after != k:
                continue
            if ev.kind == "model" and ev.state:
                w.set_model(ev.object, ev.state)
            elif ev.kind == "attach" and ev.group:
                w.attach(ev.object, ev.group)
            elif ev.kind in ("detach", "release", "move"):
                if ev.object in w.attached():
                    w.detach(ev.object)
                if ev.pose_xyz and ev.pose_quat:
                    w.set_object_pose(ev.object, ev.pose_xyz, ev.pose_quat)


def write(tl: Timeline, b: Any, lp: Any, out: Path) -> dict[str, Any]:
    from mcap.writer import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    msgdef, _ = store.generate_msgdef(JOINT_STATE, ros_version=2)
    states = joint_states(tl)
    scenes = scene_updates(tl, b, lp)
    with (out / FILE).open("wb") as fh:
        w = Writer(fh)
        w.start(profile="", library="tasp")
        js = w.register_channel("/joint_states", "cdr", w.register_schema(
            JOINT_STATE, "ros2msg", msgdef.encode()))
        sc = w.register_channel("/tasp/scene", "json", w.register_schema(
            "foxglove.SceneUpdate", "jsonschema", json.dumps(SCENE_SCHEMA).encode()))
        lg = w.register_channel("/tasp/steps", "json", w.register_schema(
            "foxglove.Log", "jsonschema", json.dumps(LOG_SCHEMA).encode()))
        records: list[tuple[int, int, int, int, bytes]] = []
        for order, (t, names, q) in enumerate(states):
            msg = {"header": {"stamp": duration(t), "frame_id": ""}, "name": names,
                   "position": q.tolist(), "velocity": [], "effort": []}
            data = bytes(store.serialize_cdr(to_ros(store, JOINT_STATE, msg), JOINT_STATE))
            records.append((nanoseconds(t), 2, order, js, data))
        for order, (t, update) in enumerate(scenes):
            records.append((nanoseconds(t), 0, order, sc,
                            json.dumps(update, sort_keys=True).encode()))
        for order, (step, skill, args, start, end) in enumerate(tl.steps):
            log = {"timestamp": _time(start), "level": 2, "name": "tasp", "file": "", "line": 0,
                   "message": f"step {step + 1}: {skill}({', '.join(args)}), "
                              f"{start:.3f} s to {end:.3f} s"}
            records.append((nanoseconds(start), 1, order, lg,
                            json.dumps(log, sort_keys=True).encode()))
        # time order; at one instant the scene, then the step, then the joints
        for ns, _kind, _order, channel, data in sorted(records):
            w.add_message(channel, log_time=ns, data=data, publish_time=ns)
        w.finish()
    return {"files": [FILE], "messages": len(records),
            "topics": ["/joint_states", "/tasp/scene", "/tasp/steps"]}
