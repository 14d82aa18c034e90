"""A bundle as one timeline of controller commands: what every exporter writes.

Why one plain model before any ROS type: the ROS 2 bag, its YAML twin and the
Foxglove file must agree on what a segment becomes (which controller, which joints,
when it starts, where the gripper is), so that mapping is decided here once, in plain
Python, and documented in docs/execution.md:

- every segment is one ``JointTrajectory`` for the controller of the joints it moves
  (``base_controller`` for a planar base's virtual joints, ``<group>_controller`` for
  a group, groups joined by ``_`` when one segment moves several); a group with a
  gripper carries its gripper joints in every trajectory, held where the gripper is;
- an ``attach`` event closes the group's gripper and a ``detach`` (or ``release``)
  opens it: a two-point ``JointTrajectory`` on ``<group>_gripper_controller``, timed
  under the gripper joints' limits, between the segments it separates;
- segments chain: each starts when the one before it (in the whole plan) ends; its
  ``time_from_start`` values are relative to that start (``start_s``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tasp_cli.bundle.reader import Bundle


@dataclass(frozen=True)
class Command:
    """One trajectory for one controller, starting at ``start_s`` on the plan's clock."""

    step: int                       # 0-based
    segment: int                    # index in the step, -1 for a gripper command
    kind: str                       # head | skill | tail | navigate | gripper
    controller: str
    joint_names: tuple[str, ...]
    times: np.ndarray               # (N,) from the command's start
    positions: np.ndarray           # (N, dof)
    velocities: np.ndarray
    accelerations: np.ndarray
    start_s: float
    event: str | None = None        # the scene event a gripper command stands for

    @property
    def end_s(self) -> float:
        return self.start_s + (float(self.times[-1]) if len(self.times) else 0.0)


@dataclass
class Timeline:
    robot: str
    commands: list[Command] = field(default_factory=list)
    steps: list[tuple[int, str, list[str], float, float]] = field(default_factory=list)
    base_joints: tuple[str, ...] = ()
    movable: tuple[str, ...] = ()
    start: dict[str, float] = field(default_factory=dict)


def build(b: Bundle, lp: Any) -> Timeline:
    """The bundle's segments and gripper commands in execution order."""
    robot = lp.manifest.model.robot
    grippers = {g: spec.gripper for g, spec in robot.groups.items() if spec.gripper}
    holder = {obj: h.group for obj, h in lp.model.robot.holding.items()}
    closed = {g: g in holder.values() for g in grippers}
    base = tuple(robot.base.joints) if robot.base.kind == "planar" else ()
    owner = {j: g for g, spec in robot.groups.items() for j in spec.joints}
    owner.update(dict.fromkeys(base, "base"))
    tl = Timeline(robot.name, base_joints=base, movable=tuple(_movable(lp)))
    tl.start = _start(b, lp, grippers, closed)
    clock = 0.0
    for st in b.plan.steps:
        step_start = clock
        for k in range(-1, len(st.segments)):    # -1: the events before every segment
            seg = st.segments[k] if k >= 0 else None
            if seg is not None and seg.points:
                cmd = _segment(st.index, k, seg, owner, grippers, closed, clock)
                tl.commands.append(cmd)
                clock = cmd.end_s
            for ev in st.events:
                group = ev.group or holder.get(ev.object)
                if ev.after != k or ev.kind not in GRIPPER_EVENTS or group not in grippers:
                    continue
                if ev.kind == "attach":
                    holder[ev.object] = group
                else:
                    holder.pop(ev.object, None)
                want = GRIPPER_EVENTS[ev.kind]
                if closed[group] != want:
                    cmd = _gripper(st.index, ev, group, grippers[group], want, clock, lp)
                    closed[group] = want
                    tl.commands.append(cmd)
                    clock = cmd.end_s
        tl.steps.append((st.index, st.skill, list(st.args), step_start, clock))
    return tl


#: scene events that move a gripper: True closes it
GRIPPER_EVENTS = {"attach": True, "detach": False, "release": False}


def _movable(lp: Any) -> list[str]:
    from tasp_cli.manifest.urdf import read_urdf

    return read_urdf(lp.manifest.resolve(lp.manifest.model.robot.urdf)).movable_joints()


def _start(b: Bundle, lp: Any, grippers: dict[str, Any], closed: dict[str, bool]
           ) -> dict[str, float]:
    """Every movable joint's value when the plan starts: the first segment that names
    it, else the first step's initiation, else 0; grippers where they are."""
    out = dict.fromkeys(_movable(lp), 0.0)
    for st in reversed(b.plan.steps):
        out.update(st.initiation)
        for seg in reversed(st.segments):
            if seg.points:
                out.update(zip(seg.joint_names, seg.points[0].positions, strict=True))
    for g, spec in grippers.items():
        out.update(zip(spec.joints, spec.closed if closed[g] else spec.open, strict=True))
    return out


def controller_of(joints: list[str], owner: dict[str, str]) -> str:
    groups = sorted({owner.get(j, "robot") for j in joints},
                    key=lambda g: (g != "base", g))
    return "_".join(groups) + "_controller"


def _segment(step: int, k: int, seg: Any, owner: dict[str, str], grippers: dict[str, Any],
             closed: dict[str, bool], clock: float) -> Command:
    names = list(seg.joint_names)
    q = np.array([p.positions for p in seg.points], dtype=float)
    v = np.array([p.velocities for p in seg.points], dtype=float)
    a = np.array([p.accelerations for p in seg.points], dtype=float)
    for g in sorted({owner.get(j) for j in names} & set(grippers)):
        spec = grippers[g]
        extra = [j for j in spec.joints if j not in names]
        values = [float(x) for x, j in zip(spec.closed if closed[g] else spec.open,
                                           spec.joints, strict=True) if j in extra]
        names += extra
        q = np.hstack([q, np.tile(values, (len(q), 1))])
        v = np.hstack([v, np.zeros((len(q), len(extra)))])
        a = np.hstack([a, np.zeros((len(q), len(extra)))])
    times = np.array([p.time_from_start for p in seg.points], dtype=float)
    return Command(step, k, seg.kind, controller_of(list(seg.joint_names), owner),
                   tuple(names), times, q, v, a, clock)


def _gripper(step: int, ev: Any, group: str, spec: Any, close: bool, clock: float, lp: Any
             ) -> Command:
    """Open or close a gripper: one rest-to-rest stretch under its joints' limits
    (the same timing as every motion, motion/timing.py's closed form)."""
    from tasp_cli.manifest.urdf import read_urdf

    info = read_urdf(lp.manifest.resolve(lp.manifest.model.robot.urdf))
    q0 = np.array(spec.closed if not close else spec.open, dtype=float)
    q1 = np.array(spec.closed if close else spec.open, dtype=float)
    d = np.abs(q1 - q0)
    vmax = np.array([info.joints[j].velocity for j in spec.joints])
    amax = np.array([lp.manifest.model.robot.acceleration_of(j) for j in spec.joints])
    duration = max(_rest_to_rest(float(di), float(vi), float(ai))
                   for di, vi, ai in zip(d, vmax, amax, strict=True))
    duration = max(duration, 1e-3)
    n = len(spec.joints)
    return Command(step, -1, "gripper", f"{group}_gripper_controller", tuple(spec.joints),
                   np.array([0.0, round(duration, 6)]), np.vstack([q0, q1]),
                   np.zeros((2, n)), np.zeros((2, n)), clock, event=f"{ev.kind} {ev.object}")


def _rest_to_rest(d: float, v: float, a: float) -> float:
    """The shortest rest-to-rest time over ``d`` under speed ``v`` and acceleration
    ``a`` (a trapezoid, or a triangle when ``d`` is short)."""
    if d <= 0:
        return 0.0
    if not math.isfinite(v):
        return 2 * math.sqrt(d / a)
    return d / v + v / a if d > v * v / a else 2 * math.sqrt(d / a)


def state_at(cmd: Command, t: float) -> np.ndarray:
    """Positions ``t`` seconds into a command, by cubic Hermite interpolation of its
    points' positions and velocities (exact for the timed profiles, motion/timing.py)."""
    times = cmd.times
    if t <= times[0] or len(times) == 1:
        return cmd.positions[0].copy()
    if t >= times[-1]:
        return cmd.positions[-1].copy()
    i = int(np.searchsorted(times, t, side="right")) - 1
    h = times[i + 1] - times[i]
    s = (t - times[i]) / h
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return (h00 * cmd.positions[i] + h10 * h * cmd.velocities[i]
            + h01 * cmd.positions[i + 1] + h11 * h * cmd.velocities[i + 1])
