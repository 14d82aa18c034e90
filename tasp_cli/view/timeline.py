"""A bundle's plan as a timeline of node poses: what the viewer page plays.

Why poses and not joint values: the page then needs no kinematics of its own, and what
it shows is the planner's forward kinematics (world/visuals.py reads PyBullet's), so the
picture and the collision checks cannot disagree. Segments are replayed as the
re-checks replay them (joint-space linear interpolation between points, scene events
between segments), sampled at least every ``MAX_DT`` seconds; the page interpolates
between samples. A segment without duration (a black box's single nominal point) is
held for ``HOLD_S`` so that it has a place on the timeline.
"""

from __future__ import annotations

import base64
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tasp_cli.bundle.format import Plan, Segment

#: Longest gap between two samples of a segment (s): the page interpolates poses
#: linearly between samples, so a rotating link cuts a chord no longer than this allows.
MAX_DT = 0.1
#: How long a segment without duration is shown (s).
HOLD_S = 0.5


@dataclass
class Samples:
    """The sampled timeline: time, and each node's pose and visibility, per sample."""

    times: list[float] = field(default_factory=list)
    poses: list[np.ndarray] = field(default_factory=list)
    shown: list[np.ndarray] = field(default_factory=list)


def build(lp: Any, plan: Plan) -> tuple[dict[str, Any], dict[str, Any]]:
    """(scene, timeline): nodes, meshes and the sampled poses; steps with their segments'
    times."""
    from tasp_cli.world.scene import World
    from tasp_cli.world.visuals import describe, node_poses

    with World.from_problem(lp) as w:
        vis = describe(w)
        s = Samples()

        def sample(t: float) -> None:
            pose, shown = node_poses(w, vis.nodes)
            s.times.append(round(t, 6))
            s.poses.append(pose)
            s.shown.append(shown)

        sample(0.0)
        t = 0.0
        steps = []
        for st in plan.steps:
            t_step, segs = t, []
            for ev in (e for e in st.events if e.after == -1):
                w.apply_event(ev)
                sample(t)
            for k, seg in enumerate(st.segments):
                t0 = t
                t = _play(w, seg, t, sample)
                segs.append({"kind": seg.kind, "t0": round(t0, 6), "t1": round(t, 6)})
                for ev in (e for e in st.events if e.after == k):
                    w.apply_event(ev)
                    sample(t)
            steps.append({"t0": round(t_step, 6), "t1": round(t, 6), "segments": segs})
        anchors = _label_anchors(w, vis.nodes)
    return _scene(vis, s, anchors), {"duration": round(t, 6), "steps": steps}


def _play(w: Any, seg: Segment, t: float, sample: Any) -> float:
    """Replay one segment from time ``t``; the time it ends."""
    if not seg.points:
        return t
    names = list(seg.joint_names)
    q = np.array([pt.positions for pt in seg.points], dtype=float)
    tf = np.array([pt.time_from_start for pt in seg.points], dtype=float)
    w.set_positions(names, q[0])
    sample(t)
    if len(q) == 1 or tf[-1] <= tf[0]:
        w.set_positions(names, q[-1])
        sample(t + HOLD_S)
        return t + HOLD_S
    for i in range(len(q) - 1):
        dt = max(float(tf[i + 1] - tf[i]), 0.0)
        n = max(1, math.ceil(dt / MAX_DT - 1e-9))
        for j in range(1, n + 1):
            a = j / n
            w.set_positions(names, (1 - a) * q[i] + a * q[i + 1])
            sample(t + float(tf[i] - tf[0]) + a * dt)
    return t + float(tf[-1] - tf[0])


def _label_anchors(w: Any, nodes: list[Any]) -> dict[str, float]:
    """Height of each object's label above its frame: the top of its box at the end."""
    out = {}
    for name in dict.fromkeys(n.owner for n in nodes if n.owner != w.robot_name):
        _, hi = w.aabb(name)
        z = float(w.object_pose(name)[0][2])
        out[name] = round(float(hi[2]) - z + 0.05, 4)
    return out


def _scene(vis: Any, s: Samples, anchors: dict[str, float]) -> dict[str, Any]:
    poses = np.stack(s.poses).astype(np.float32)      # (samples, nodes, 7)
    shown = np.stack(s.shown)                          # (samples, nodes)
    nodes = []
    for i, node in enumerate(vis.nodes):
        track = poses[:, i, :]
        entry: dict[str, Any] = {"owner": node.owner, "name": node.name,
                                 "shapes": [sh.to_json() for sh in node.shapes]}
        if np.ptp(track, axis=0).max() > 1e-7:
            entry["track"] = _b64(np.ascontiguousarray(track))
        else:
            entry["pose"] = [round(float(x), 6) for x in track[0]]
        if shown[:, i].all():
            pass
        elif not shown[:, i].any():
            entry["hidden"] = True
        else:
            entry["shown"] = _b64(shown[:, i].astype(np.uint8))
        nodes.append(entry)
    meshes = [{"vertices": _b64(v), "faces": _b64(f)} for v, f in vis.meshes]
    return {"times": s.times, "nodes": nodes, "meshes": meshes, "label_height": anchors}


def _b64(a: np.ndarray) -> str:
    """Little-endian bytes (what the page's typed arrays read on every machine here)."""
    le = np.ascontiguousarray(a).astype(a.dtype.newbyteorder("<"))
    return base64.b64encode(le.tobytes()).decode("ascii")
