"""Trajectory timing (motion/timing.py): ruckig's phase-synchronized stretches against
the closed-form optimum, limits at every point and between points, rest at corners,
straight stretches whatever the interpolation, strictly increasing times."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tasp_cli.motion.space import JointSpace
from tasp_cli.motion.timing import segment_duration, stretches, time_parameterize

SPACE = JointSpace(("a", "b", "c"), np.full(3, -10.0), np.full(3, 10.0))
V = np.array([1.0, 0.5, 2.0])
A = np.array([2.0, 1.0, 0.5])


def _hermite(t0: float, t1: float, p0: np.ndarray, v0: np.ndarray, p1: np.ndarray,
             v1: np.ndarray, t: float) -> np.ndarray:
    h, s = t1 - t0, (t - t0) / (t1 - t0)
    return ((2 * s**3 - 3 * s**2 + 1) * p0 + (s**3 - 2 * s**2 + s) * h * v0
            + (-2 * s**3 + 3 * s**2) * p1 + (s**3 - s**2) * h * v1)


waypoints = st.lists(st.lists(st.floats(-3, 3), min_size=3, max_size=3), min_size=2,
                     max_size=6)


@settings(max_examples=60, deadline=None)
@given(waypoints)
def test_every_path_keeps_the_limits_and_rests_at_corners(pts: list[list[float]]) -> None:
    path = np.array(pts)
    tr = time_parameterize(SPACE, path, V, amax=A)
    t, q, v, a = tr.time_from_start, tr.positions, tr.velocities, tr.accelerations
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    assert np.all(np.abs(v) <= V + 1e-9) and np.all(np.abs(a) <= A + 1e-9)
    assert np.all(np.abs(np.diff(q, axis=0)) / np.diff(t)[:, None] <= V + 1e-9)
    assert np.all(np.abs(np.diff(v, axis=0)) / np.diff(t)[:, None] <= A + 1e-9)
    # the total is the sum of each stretch's closed-form optimum (an oracle apart from ruckig)
    parts = stretches(SPACE, path)
    assert tr.duration == pytest.approx(sum(segment_duration(q1 - q0, V, A)
                                            for q0, q1 in parts), abs=1e-9)
    # every corner is a point at rest, and the path ends at its last waypoint
    ends = [p[1] for p in parts]
    for e in ends:
        k = int(np.argmin(np.linalg.norm(q - e, axis=1)))
        assert np.allclose(q[k], e, atol=1e-9) and np.allclose(v[k], 0.0, atol=1e-12)
    if parts:
        assert np.allclose(q[-1], path[-1], atol=1e-9)


def test_cubic_hermite_between_points_stays_on_the_straight_stretch() -> None:
    q0, q1 = np.array([0.0, 0.0, 0.0]), np.array([2.0, -0.5, 0.3])
    tr = time_parameterize(SPACE, np.vstack([q0, q1]), V, amax=A)
    d = q1 - q0
    for i in range(len(tr.time_from_start) - 1):
        t0, t1 = tr.time_from_start[i], tr.time_from_start[i + 1]
        for t in np.linspace(t0, t1, 7):
            x = _hermite(t0, t1, tr.positions[i], tr.velocities[i], tr.positions[i + 1],
                         tr.velocities[i + 1], t)
            s = float(x @ d) / float(d @ d)
            assert np.allclose(x, q0 + s * d, atol=1e-9) and -1e-9 <= s <= 1 + 1e-9


def test_a_long_stretch_is_a_trapezoid_with_its_switch_points() -> None:
    tr = time_parameterize(SPACE, np.array([[0.0, 0, 0], [4.0, 0, 0]]), V, amax=A)
    # joint a leads: ramp v/a = 0.5 s, cruise (4 - 0.5) / 1 = 3.5 s
    assert tr.time_from_start.tolist() == pytest.approx([0.0, 0.5, 4.0, 4.5])
    assert tr.velocities[:, 0].tolist() == pytest.approx([0.0, 1.0, 1.0, 0.0])
    assert tr.accelerations[:, 0].tolist() == pytest.approx([2.0, 0.0, -2.0, 0.0])


def test_collinear_waypoints_are_one_stretch_and_repeats_are_dropped() -> None:
    path = np.array([[0.0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0]])
    parts = stretches(SPACE, path)
    assert [p[1].tolist() for p in parts] == [[2, 0, 0], [2, 1, 0]]


def test_a_wrapping_yaw_turns_the_short_way_unwrapped() -> None:
    se2 = JointSpace(("x", "y", "yaw"), np.array([-1, -1, 0]), np.array([1, 1, 0]), "se2")
    tr = time_parameterize(se2, np.array([[0, 0, 3.0], [0, 0, -3.0]]), np.ones(3),
                           amax=np.ones(3))
    assert tr.positions[-1][2] == pytest.approx(2 * math.pi - 3.0)
    assert np.all(np.diff(tr.positions[:, 2]) >= 0)


def test_bad_limits_are_refused() -> None:
    from tasp_cli.motion.result import MotionError

    with pytest.raises(MotionError, match="acceleration"):
        time_parameterize(SPACE, np.zeros((2, 3)), V, amax=np.zeros(3))
