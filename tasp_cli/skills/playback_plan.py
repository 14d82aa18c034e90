"""Planning a trajectory playback whole, before the tool moves.

Why: waypoint-by-waypoint IK, moving as it goes, finds out that the path cannot be
followed only where it fails, with the arm already half way along it. Two causes are
common, and neither can be repaired from where the arm has got to:

- a joint reaches its limit part way (an elbow folding as a lift brings the wrist
  towards the shoulder). On an arm whose elbow angle is set by the wrist's distance
  from the shoulder (a 7-DoF arm with spherical shoulder and wrist), no other arm
  configuration at the same tool pose helps; a start elsewhere inside the initiation
  envelope does: the whole path moves with its start;
- the arm meets itself or the other arm on the way (a forearm grazing the arm that
  holds the jar), which another arm configuration at the same start, or a start turned
  inside the envelope, avoids.

So the playback is traced as one joint path (IK seeded waypoint to waypoint, each
configuration checked for the arm meeting the robot itself) before anything moves. Only
the robot's own links are checked here: the robot knows its joints exactly, but objects
only as perceived, so what the tool meets in the world is left to the executed motion's
check, as before. If the trace fails, other starts are traced, a bounded number of each
kind: the start shifted inside the initiation envelope so that the unreachable waypoint
lands where the arm came closest to it, the same start reached with the arm's
redundancy spent elsewhere, and the start moved along and about its own axes. A start
elsewhere must keep the path's end inside the termination envelope. A start other than
the arm's own is reached by a lead-in (a straight tool line, or a self-motion at the
start pose), which is part of the traced path.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from tasp_cli.world.transforms import (
    angle_between,
    compose,
    invert,
    normalize,
    quat_conj,
    quat_mul,
    rotation_vector,
    slerp,
)

if TYPE_CHECKING:
    from tasp_cli.skills.protocol import Pose, SkillContext

#: How closely the tool follows each waypoint, m and rad.
TOL = (0.005, 0.05)
#: Largest joint step between consecutive waypoints, rad (more: another IK branch).
JUMP = 0.4
#: Share of the initiation envelope's tolerance a shifted start may use (the rest is
#: the margin for the head's own error).
ENVELOPE_SHARE = 0.8
#: How far past the closest reach of the failing waypoint a shift goes (off the limit).
OVERSHOOT = 1.5
#: Shifted starts traced, at most (each from the failure of the previous).
MAX_SHIFTS = 3
#: Other arm configurations at the start traced, at most.
MAX_SWIVELS = 6
#: Seed offsets, rad, along each joint, from which other configurations are found.
SWIVEL_SEEDS = (0.3, 0.6, 1.0)
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])
#: Resolution of a lead-in, m and rad.
LEAD_STEP = (0.002, 0.02)


@dataclass
class Trace:
    """A traced playback: the configurations in order (the lead-in first), or where it
    failed (``failed``: the index of the target not reached, ``why``)."""

    path: list[np.ndarray] = field(default_factory=list)
    lead: int = 0
    failed: int | None = None
    why: str = ""
    start: Pose | None = None

    @property
    def ok(self) -> bool:
        return self.failed is None


class PlaybackPlanner:
    """Traces a playback's waypoint targets (tool poses relative to the start) for one
    arm, from the arm's configuration now, or from other starts when that fails."""

    def __init__(self, ctx: SkillContext, group: str, tool: tuple[str, str] | None,
                 start: Pose, offsets: list[Pose], q0: np.ndarray,
                 end: tuple[Pose, float, float] | None = None) -> None:
        self.ctx, self.group, self.tool = ctx, group, tool
        self.start, self.offsets, self.q0 = start, offsets, q0
        #: where the termination envelope says the skill ends, and its tolerances
        self.end = end
        self.joints = ctx.joints(group)
        self.tried = 0
        self.best = Trace()
        self.shifted: list[Pose] = []

    # ------------------------------------------------------------------ tracing
    def step_ik(self, target: Pose, q: np.ndarray) -> np.ndarray | None:
        """IK for the next waypoint near the last one; a nudge gets an arm out of a
        singularity."""
        for attempt in range(4):
            seed = q if attempt == 0 else q + self.ctx.rng.normal(0.0, 0.05, len(q))
            sol = self.ctx.ik(self.group, target, tool=self.tool, seed=seed,
                              tol_xyz=TOL[0], tol_rpy=TOL[1])
            if sol is not None and float(np.max(np.abs(sol - q))) <= JUMP:
                return sol
        return None

    def trace(self, start: Pose, q: np.ndarray, lead: list[Pose] | None = None,
              lead_q: list[np.ndarray] | None = None) -> Trace:
        """The whole path from ``q``: the lead-in (tool poses, or configurations already
        solved), then every waypoint relative to ``start``; stops at the first target
        out of reach or meeting the robot itself."""
        out = Trace(start=start, lead=len(lead_q or []) + len(lead or []))
        if lead_q:
            for qi in lead_q:
                if not self._free(qi, out, len(out.path)):
                    return out
                out.path.append(qi)
            q = lead_q[-1]
        targets = list(lead or []) + [compose(start, o) for o in self.offsets]
        for target in targets:
            sol = self.step_ik(target, q)
            if sol is None:
                out.failed, out.why = len(out.path), "out of reach"
                return out
            if not self._free(sol, out, len(out.path)):
                return out
            out.path.append(sol)
            q = sol
        return out

    def _free(self, q: np.ndarray, out: Trace, index: int) -> bool:
        """The arm clear of itself and the robot's other arms: what the robot knows
        exactly (its joints and links). What it meets in the world, where objects are
        only as perceived, the executed motion's own check finds, as before."""
        hit = self.ctx.self_collides(self.joints, q)
        if hit:
            out.failed, out.why = index, "collides with itself"
        return not hit

    # ------------------------------------------------------------------ planning
    def plan(self, envelope: tuple[Pose, float, float] | None) -> Trace:
        """The playback from where the arm is; else from another start (within the
        ``envelope``: the initiation target and its tolerances), the first that
        traces whole; else the first failure."""
        first = self.trace(self.start, self.q0)
        if first.ok:
            return first
        self.best = first
        # a waypoint out of reach is first a matter of where the path lies, a collision
        # of how the arm is folded along it; shifts follow the start that got furthest
        kinds = [self._shifts, self._swivels, self._nudges, self._shifts]
        if first.why != "out of reach":
            kinds = [self._swivels, self._nudges, self._shifts]
        for kind in kinds:
            for alt in kind(envelope):
                if alt.ok:
                    return alt
                if alt.why == "out of reach" and progress(alt) > progress(self.best):
                    self.best = alt
        return first

    def _shifts(self, envelope: tuple[Pose, float, float] | None) -> Iterator[Trace]:
        """Traces from starts shifted inside the envelope, each from the failure of
        the trace that got furthest so far."""
        for _ in range(MAX_SHIFTS if envelope is not None else 0):
            assert envelope is not None
            alt = self._shifted(self.best, envelope)
            if alt is None:
                return
            yield alt

    def _nudges(self, envelope: tuple[Pose, float, float] | None) -> Iterator[Trace]:
        """Traces from starts moved inside the envelope along and about the start's
        own axes (the frame the path is given in), for a path that meets something
        whichever way the arm is folded."""
        if envelope is None:
            return
        _, tol_xyz, tol_rpy = envelope
        lim_r = min(tol_rpy, math.pi)
        for axis, sign, turn in itertools.product(range(3), (1.0, -1.0), (False, True)):
            delta = np.zeros(3)
            delta[axis] = sign * ENVELOPE_SHARE * (lim_r if turn else tol_xyz)
            nudge = (np.zeros(3), rotvec_quat(delta)) if turn else (delta, IDENTITY)
            moved = clamp(compose(self.start, nudge), envelope)
            if not self.ends_inside(moved):
                continue
            self.tried += 1
            yield self.trace(moved, self.q0, lead=line(self.start, moved))

    def ends_inside(self, start: Pose) -> bool:
        """Whether the path from ``start`` still ends inside ENVELOPE_SHARE of the
        termination envelope: a start elsewhere moves the end with it (a turn of the
        start swings the end by the path's length), and the skill's end is what the
        next motion was planned from."""
        if self.end is None or not self.offsets:
            return True
        goal, tol_xyz, tol_rpy = self.end
        end = compose(start, self.offsets[-1])
        if float(np.linalg.norm(end[0] - goal[0])) > ENVELOPE_SHARE * tol_xyz:
            return False
        return tol_rpy >= math.pi or angle_between(end[1], goal[1]) <= ENVELOPE_SHARE * tol_rpy

    def _swivels(self, envelope: object = None) -> Iterator[Trace]:
        """Traces from other configurations at the start pose, nearest first, each
        reached by a self-motion (IK at the start pose along the way)."""
        found: list[np.ndarray] = []
        for step in SWIVEL_SEEDS:
            for j in range(len(self.q0)):
                for sign in (1.0, -1.0):
                    seed = self.q0.copy()
                    seed[j] += sign * step
                    sol = self.ctx.ik(self.group, self.start, tool=self.tool, seed=seed,
                                      tol_xyz=0.5 * TOL[0], tol_rpy=0.5 * TOL[1])
                    if sol is None or float(np.max(np.abs(sol - self.q0))) < 0.1:
                        continue
                    if all(float(np.max(np.abs(sol - f))) >= 0.1 for f in found):
                        found.append(sol)
        found.sort(key=lambda s: float(np.max(np.abs(s - self.q0))))
        traced = 0
        for cand in found:
            if traced >= MAX_SWIVELS:
                return
            lead = self._self_motion(cand)
            if lead is None:
                continue
            traced += 1
            self.tried += 1
            yield self.trace(self.start, self.q0, lead_q=lead)

    def _self_motion(self, goal: np.ndarray) -> list[np.ndarray] | None:
        """Configurations from the arm's own to ``goal`` keeping the tool at the start
        pose (each solved from the straight joint interpolation), or None."""
        n = max(1, math.ceil(float(np.max(np.abs(goal - self.q0))) / 0.1))
        q, out = self.q0, []
        for k in range(1, n + 1):
            seed = self.q0 + (goal - self.q0) * (k / n)
            sol = self.ctx.ik(self.group, self.start, tool=self.tool, seed=seed,
                              tol_xyz=TOL[0], tol_rpy=TOL[1])
            if sol is None or float(np.max(np.abs(sol - q))) > JUMP:
                return None
            out.append(sol)
            q = sol
        return out

    def _shifted(self, last: Trace, envelope: tuple[Pose, float, float]) -> Trace | None:
        """A trace from a start shifted so that the waypoint ``last`` failed at lands
        where the arm came closest to it (past it by OVERSHOOT), kept inside the
        envelope; None when the failure is not one of reach or the shift is nil."""
        if last.why != "out of reach" or last.failed is None or last.start is None:
            return None
        k = last.failed - last.lead        # index among the waypoints (-1.. : lead-in)
        if k < 0:
            return None
        q = last.path[-1] if last.path else self.q0
        target = compose(last.start, self.offsets[k])
        near = self.ctx.ik(self.group, target, tool=self.tool, seed=q, tol_xyz=0.2,
                           tol_rpy=math.pi / 2)
        if near is None:
            return None
        reached = self.ctx.tool_pose(self.group, self.tool, q=near)
        want = compose(reached, invert(self.offsets[k]))      # the start that lands there
        shifted = clamp(extend(last.start, want, OVERSHOOT), envelope)
        if not self.ends_inside(shifted):      # as far as the end allows, if anywhere
            shifted = extend(self.start, shifted, 0.5)
            if not self.ends_inside(shifted):
                return None
        if any(same_pose(shifted, s) for s in [self.start, *self.shifted]):
            return None
        self.shifted.append(shifted)
        self.tried += 1
        return self.trace(shifted, self.q0, lead=line(self.start, shifted))


def progress(t: Trace) -> int:
    """How many of the waypoints a failed trace reached."""
    return (t.failed if t.failed is not None else len(t.path)) - t.lead


def same_pose(a: Pose, b: Pose) -> bool:
    return float(np.linalg.norm(a[0] - b[0])) < 1e-4 and float(np.linalg.norm(
        rotation_vector(quat_mul(a[1], quat_conj(b[1]))))) < 1e-3


def extend(a: Pose, b: Pose, factor: float) -> Pose:
    """The pose ``factor`` times as far from ``a`` as ``b`` is (rotation included)."""
    rv = rotation_vector(quat_mul(b[1], quat_conj(a[1]))) * factor
    return a[0] + factor * (b[0] - a[0]), normalize(quat_mul(rotvec_quat(rv), a[1]))


def clamp(pose: Pose, envelope: tuple[Pose, float, float]) -> Pose:
    """``pose`` pulled inside ENVELOPE_SHARE of the envelope around its target."""
    goal, tol_xyz, tol_rpy = envelope
    d = pose[0] - goal[0]
    r = float(np.linalg.norm(d))
    lim = ENVELOPE_SHARE * tol_xyz
    pos = goal[0] + (d * (lim / r) if r > lim else d)
    rv = rotation_vector(quat_mul(pose[1], quat_conj(goal[1])))
    ang = float(np.linalg.norm(rv))
    lim_r = ENVELOPE_SHARE * tol_rpy if tol_rpy < math.pi else math.inf
    if ang > lim_r:
        rv = rv * (lim_r / ang)
    return pos, normalize(quat_mul(rotvec_quat(rv), goal[1]))


def rotvec_quat(rv: np.ndarray) -> np.ndarray:
    ang = float(np.linalg.norm(rv))
    if ang < 1e-12:
        return np.array([0.0, 0.0, 0.0, 1.0])
    axis = rv / ang
    return np.array([*(axis * math.sin(ang / 2)), math.cos(ang / 2)])


def line(a: Pose, b: Pose) -> list[Pose]:
    """Tool poses along the straight line from ``a`` to ``b`` (``b`` included)."""
    dist = float(np.linalg.norm(b[0] - a[0]))
    ang = 2 * math.acos(min(1.0, abs(float(np.dot(a[1], b[1])))))
    n = max(1, math.ceil(max(dist / LEAD_STEP[0], ang / LEAD_STEP[1])))
    return [((1 - t) * a[0] + t * b[0], slerp(a[1], b[1], t))
            for t in (k / n for k in range(1, n + 1))]
