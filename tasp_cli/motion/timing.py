"""Time parameterization of a waypoint path under per-joint velocity and acceleration limits.

Why rest at every corner: the path is piecewise linear in joint space, and it is the
straight pieces that were collision-checked (densely, by every checker here). A
motion that keeps a non-zero speed through a corner either leaves those pieces (a
blend) or needs an infinite acceleration. So the path is cut at its corners (waypoints
where the direction changes; collinear waypoints are passed through), and each
straight stretch is one synchronized rest-to-rest motion of all joints: every joint
follows the same scalar profile, so the motion stays on the stretch whatever
interpolation a consumer uses between its points.

Why ruckig, and along the path parameter: ruckig is a library made for time-optimal
state-to-state motion under velocity, acceleration and jerk limits, a compiled
extension whose import costs ~5 ms (toppra pulls in scipy and matplotlib, ~1.5 s a
run). Its multi-joint phase synchronization falls back to time synchronization,
which leaves the straight line, when the joints' own profiles cannot share phases (a
triangle for one joint, a trapezoid for another), so each stretch is timed as one
degree of freedom, its path parameter s in [0, 1] (q = q0 + s d), under the
tightest joint's limits scaled by |d_i|. URDFs give no jerk limit, so jerk is
unbounded: each stretch is the time-optimal trapezoid (or triangle) along the line,
which ``segment_duration`` also gives in closed form (the tests' oracle).

Each stretch is written as the points where its phases switch (rest, end of
acceleration, start of deceleration, rest), with the profile's exact position,
velocity and acceleration there (the acceleration of the phase that starts at the
point). Interpolating between points with position and velocity (cubic Hermite, what
ROS controllers do when given velocities) reproduces the profile exactly.
"""

from __future__ import annotations

import math
import threading
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.motion.result import MotionError, Trajectory
from tasp_cli.motion.space import Array, JointSpace

#: directions closer than this (1 - cosine) count as collinear: one stretch, no stop
COLLINEAR = 1e-9
#: shorter moves than this (joint-space norm) are no motion (a repeated waypoint)
STILL = 1e-9


def segment_duration(delta: Array, vmax: Array, amax: Array) -> float:
    """Shortest duration of one synchronized rest-to-rest stretch moving the joints by
    ``delta`` (closed form, the same as ruckig's for unbounded jerk): with
    V = max |d_i|/v_i and A = max |d_i|/a_i, cruise time plus ramp u = max(V, sqrt(A)),
    ramp ta = A / u, T = u + ta."""
    d = np.abs(np.asarray(delta, dtype=float))
    a_need = float(np.max(d / amax)) if d.size else 0.0
    if a_need <= 0.0:
        return 0.0
    u = max(float(np.max(d / vmax)), math.sqrt(a_need))
    return u + a_need / u


def stretches(space: JointSpace, path: Array) -> list[tuple[Array, Array]]:
    """The path as straight (start, end) pieces: repeated waypoints dropped, collinear
    runs merged. Ends are unwrapped: start + the short-way difference."""
    out: list[tuple[Array, Array]] = []
    cur = np.asarray(path[0], dtype=float)
    for q in path[1:]:
        d = space.difference(cur if not out else out[-1][1], q)
        if float(np.linalg.norm(d)) <= STILL:
            continue
        if out:
            s0, s1 = out[-1]
            prev = s1 - s0
            cos = float(prev @ d) / (float(np.linalg.norm(prev)) * float(np.linalg.norm(d)))
            if cos >= 1.0 - COLLINEAR:
                out[-1] = (s0, s1 + d)
                continue
            out.append((s1, s1 + d))
        else:
            out.append((cur, cur + d))
    return out


_LOCAL = threading.local()


def _ruckig() -> tuple[Any, Any, Any, tuple[Any, ...]]:
    """One 1-DoF ruckig solver, its input (rest at 0 to rest at 1, unbounded jerk) and
    output per thread, made once: building them per stretch cost more than solving."""
    made = getattr(_LOCAL, "solver", None)
    if made is None:
        from ruckig import InputParameter, Result, Ruckig, Trajectory

        inp = InputParameter(1)
        inp.current_position, inp.target_position = [0.0], [1.0]
        inp.max_jerk = [math.inf]
        made = _LOCAL.solver = (Ruckig(1), inp, Trajectory(1),
                                (Result.Working, Result.Finished))
    return made


def _rest_to_rest(q0: Array, q1: Array, v: Array, a: Array
                  ) -> tuple[list[float], list[tuple[Array, Array, Array]], Array]:
    """One stretch, timed by ruckig along its path parameter s in [0, 1] (q = q0 + s d):
    the phase-switch times and (p, v, a) at each, the final rest included, the start
    excluded (the previous stretch's end), and the acceleration at the start."""
    d = q1 - q0
    # joints whose share of the stretch is round-off would divide a limit by nearly
    # nothing (an overflow); they move with the others all the same
    moving = np.abs(d) > 1e-12 * float(np.max(np.abs(d)))
    rk, inp, traj, ok = _ruckig()
    inp.max_velocity = [float(np.min(v[moving] / np.abs(d[moving])))]
    inp.max_acceleration = [float(np.min(a[moving] / np.abs(d[moving])))]
    res = rk.calculate(inp, traj)
    if res not in ok:
        raise MotionError(f"ruckig could not time the stretch {q0.tolist()} -> "
                          f"{q1.tolist()}: {res}")
    bounds = np.cumsum(traj.profiles[0][0].t)
    times = sorted({float(t) for t in bounds if 1e-9 < t < traj.duration - 1e-9})
    times.append(float(traj.duration))
    states = []
    for t in times:
        (sp,), (sv,), (sa,) = traj.at_time(t)
        states.append((q0 + sp * d, sv * d, sa * d))
    states[-1] = (q1.copy(), np.zeros_like(d), np.zeros_like(d))   # the end, exactly
    # the first phase is the constant acceleration that reaches the first state's speed
    a_start = states[0][1] / times[0] if len(times) > 1 else np.zeros_like(d)
    return times, states, a_start


def time_parameterize(space: JointSpace, path: ArrayLike, vmax: ArrayLike, *,
                      amax: ArrayLike, scale: float = 1.0) -> Trajectory:
    """Time ``path`` with every joint within ``scale`` times its velocity and
    acceleration limits, resting at every corner. Time starts at 0 and strictly
    increases; positions are unwrapped (a base yaw may leave [-pi, pi)) so that
    consumers interpolating between points turn the short way."""
    path = np.asarray(path, dtype=float)
    v = np.asarray(vmax, dtype=float).reshape(-1)
    a = np.asarray(amax, dtype=float).reshape(-1)
    if path.ndim != 2 or path.shape[1] != space.dim or len(path) == 0:
        raise MotionError(f"a path of shape {path.shape} for a {space.dim}-joint space")
    if v.shape != (space.dim,) or not np.all(v > 0):
        raise MotionError(f"need {space.dim} positive velocity limits, got {v.tolist()}")
    if a.shape != (space.dim,) or not np.all(a > 0):
        raise MotionError(f"need {space.dim} positive acceleration limits, got {a.tolist()}")
    if not 0 < scale <= 1:
        raise MotionError(f"the velocity scale must be in (0, 1], got {scale}")
    v, a = np.minimum(v * scale, 1e6), np.minimum(a * scale, 1e6)
    zero = np.zeros(space.dim)
    pos, vel, acc, times = [path[0].copy()], [zero], [zero], [0.0]
    for q0, q1 in stretches(space, path):
        t0 = times[-1]
        ts, states, a_start = _rest_to_rest(q0, q1, v, a)
        acc[-1] = a_start            # the point at rest starts this stretch's ramp
        for t, (p, dv, da) in zip(ts, states, strict=True):
            times.append(t0 + t)
            pos.append(p)
            vel.append(dv)
            acc.append(da)
    return Trajectory(space.names, np.asarray(pos), np.asarray(times),
                      np.asarray(vel), np.asarray(acc))
