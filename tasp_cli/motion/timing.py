"""Time parameterization of a waypoint path under per-joint velocity limits.

Why this simple form: URDFs give velocity limits only, and the skills downstream
(playback, simulation) need times that never ask a joint to exceed them. Each
segment is a synchronized motion of all joints: its duration is set by the joint
that needs longest. With acceleration limits too, each segment is a rest-to-rest
trapezoid shared by all joints, whose shortest duration has a closed form.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.motion.result import MotionError, Trajectory
from tasp_cli.motion.space import Array, JointSpace


def segment_duration(delta: Array, vmax: Array, amax: Array | None = None) -> float:
    """Shortest duration of one synchronized segment moving the joints by ``delta``.

    Velocity only: T = max |d_i| / v_i. With accelerations, every joint follows the
    same normalized trapezoid (accelerate for ta, cruise, decelerate for ta); with
    u = T - ta, joint i needs |d_i| / u <= v_i and |d_i| / (u ta) <= a_i, so with
    V = max |d_i|/v_i and A = max |d_i|/a_i the optimum is u = max(V, sqrt(A)),
    ta = A / u, T = u + ta."""
    d = np.abs(delta)
    v_need = float(np.max(d / vmax)) if d.size else 0.0
    if amax is None:
        return v_need
    a_need = float(np.max(d / amax)) if d.size else 0.0
    if a_need <= 0.0:
        return 0.0
    u = max(v_need, math.sqrt(a_need))
    return u + a_need / u


def time_parameterize(space: JointSpace, path: Array, vmax: ArrayLike, *,
                      amax: ArrayLike | None = None, scale: float = 1.0) -> Trajectory:
    """Times for the waypoints of ``path`` with every joint at most ``scale`` times its
    velocity limit (and acceleration limit, if given). Time starts at 0 and never
    decreases; segments of zero length take zero time."""
    path = np.asarray(path, dtype=float)
    v = np.asarray(vmax, dtype=float).reshape(-1)
    if path.ndim != 2 or path.shape[1] != space.dim:
        raise MotionError(f"a path of shape {path.shape} for a {space.dim}-joint space")
    if v.shape != (space.dim,) or not np.all(v > 0):
        raise MotionError(f"need {space.dim} positive velocity limits, got {v.tolist()}")
    if not 0 < scale <= 1:
        raise MotionError(f"the velocity scale must be in (0, 1], got {scale}")
    a = None
    if amax is not None:
        a = np.asarray(amax, dtype=float).reshape(-1) * scale
        if a.shape != (space.dim,) or not np.all(a > 0):
            raise MotionError(f"need {space.dim} positive acceleration limits")
    deltas = space.difference(path[:-1], path[1:]) if len(path) > 1 else np.empty((0,))
    times = [0.0]
    for delta in deltas:
        times.append(times[-1] + segment_duration(delta, v * scale, a))
    # Positions are unwrapped (a base yaw may leave [-pi, pi)) so that interpolating
    # between consecutive points, as trajectory consumers do, turns the short way.
    positions = path.copy()
    if len(path) > 1 and space.wrap.any():
        positions[1:] = path[0] + np.cumsum(deltas, axis=0)
    return Trajectory(space.names, positions, np.asarray(times, dtype=float))
