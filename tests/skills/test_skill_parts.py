"""The geometry inside the simulated skills, on its own: the wiping pattern
(``force_control``'s rows, strokes and gaps), the playback's waypoints
(``trajectory_playback``) and where a re-planned playback may start
(``playback_plan``). The skills run end to end in tests/simulate; these pin down
what their planning parts decide, with no simulation.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from tasp_cli.skills.playback_plan import ENVELOPE_SHARE, clamp, extend, line
from tasp_cli.skills.trajectory_playback import waypoints
from tasp_cli.skills.wipe_plan import densify, pattern, rows_for, same_base, uncovered
from tasp_cli.world.transforms import angle_between, pose_from


def test_rows_cover_the_surface_across_with_the_fewest_strokes() -> None:
    size = np.array([0.0, 0.3, 1.0])        # (normal, y, z) extent of the surface
    foot = np.array([0.0, 0.1, 0.1])
    rows, horizontal = rows_for(size, foot, 1)
    # 1.0 m across z in 0.1 m rows overlapping 20 %: (1.0 - 0.1) / 0.08 + 1 rows, up
    # against 0.3 m across y: fewer rows, so the strokes run along z
    assert (rows, horizontal) == (math.ceil((0.3 - 0.1) / 0.08) + 1, False)
    assert rows_for(size, foot, 9) == (9, False)                  # at least as asked
    assert rows_for(np.array([0.0, 0.05, 0.05]), foot, 1) == (1, True)   # one stroke does


def test_the_pattern_zigzags_inside_the_surface() -> None:
    lo, hi = np.array([0.0, -0.5, 0.0]), np.array([0.0, 0.5, 0.4])
    foot = np.array([0.0, 0.2, 0.1])
    pts = pattern(lo, hi, foot, 3, True)
    assert len(pts) == 6
    for y, z in pts:   # the tool stays inset by half its footprint
        assert -0.4 - 1e-12 <= y <= 0.4 + 1e-12 and 0.05 - 1e-12 <= z <= 0.35 + 1e-12
    # rows alternate direction (a zigzag, no jump back across the surface)
    assert pts[0][0] > pts[1][0] and pts[2][0] < pts[3][0] and pts[4][0] > pts[5][0]
    np.testing.assert_allclose([pts[1], pts[2]], [(-0.4, 0.35), (-0.4, 0.2)])


def test_densify_keeps_the_ends_and_bounds_the_step() -> None:
    pts = densify([(0.0, 0.0), (0.1, 0.0), (0.1, 0.25)], 0.03)
    assert pts[0] == (0.0, 0.0) and pts[-1] == (0.1, 0.25)
    assert max(math.dist(a, b) for a, b in itertools.pairwise(pts)) <= 0.03 + 1e-12


def test_uncovered_stretches_are_what_no_stroke_reached() -> None:
    row = [(x / 10, 0.0) for x in range(11)]
    covered = [((0.0, 0.0), (0.3, 0.0)), ((0.6, 0.0), (0.65, 0.0))]
    assert uncovered(row, covered) == [[(0.4, 0.0), (0.5, 0.0)], row[7:]]
    assert uncovered(row, [((0.0, 0.0), (1.0, 0.0))]) == []
    assert uncovered(row, [((0.0, 0.1), (1.0, 0.1))]) == [row]   # another row's stroke
    assert same_base(None, None) and not same_base(None, np.zeros(3))
    assert same_base(np.zeros(3), np.full(3, 1e-7))


def test_playback_waypoints_follow_the_path_and_turn_back() -> None:
    path = np.array([[1.0, 2.0, 3.0], [1.1, 2.0, 3.0], [1.1, 2.2, 3.0]])
    pts = waypoints(path, 0.0, step=0.01)
    np.testing.assert_allclose(pts[0][0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(pts[-1][0], path[-1] - path[0])
    gaps = [float(np.linalg.norm(b[0] - a[0])) for a, b in itertools.pairwise(pts)]
    assert max(gaps) <= 0.01 + 1e-12 and all(t == 0.0 for _, t in pts)
    twisted = waypoints(path, 1.0, step=0.05, turn=0.1)
    turns = [t for _, t in twisted]
    assert max(turns) == 1.0 and turns[-1] == 0.0     # turned, then back where it ends
    assert max(abs(b - a) for a, b in itertools.pairwise(turns)) <= 0.1 + 1e-12


def test_a_shifted_playback_start_stays_inside_its_share_of_the_envelope() -> None:
    goal = pose_from([0.5, 0.0, 1.0], [math.pi, 0.0, 0.0])
    far = pose_from([0.53, 0.04, 1.0], [math.pi, 0.3, 0.0])       # 5 cm, 0.3 rad off
    inside = clamp(far, (goal, 0.01, 0.1))
    assert float(np.linalg.norm(inside[0] - goal[0])) == pytest.approx(ENVELOPE_SHARE * 0.01)
    assert angle_between(inside[1], goal[1]) == pytest.approx(ENVELOPE_SHARE * 0.1, abs=1e-6)
    near = pose_from([0.502, 0.0, 1.0], [math.pi, 0.02, 0.0])
    kept = clamp(near, (goal, 0.01, 0.1))                         # already inside: as it is
    np.testing.assert_allclose(kept[0], near[0])
    assert angle_between(kept[1], near[1]) < 1e-9
    # 1.5 times as far, the rotation included
    past = extend(goal, near, 1.5)
    np.testing.assert_allclose(past[0], [0.503, 0.0, 1.0], atol=1e-12)
    assert angle_between(past[1], goal[1]) == pytest.approx(0.03, abs=1e-6)
    # a lead-in ends exactly at its target, in steps of at most 2 mm / 0.02 rad
    steps = line(goal, inside)
    np.testing.assert_allclose(steps[-1][0], inside[0])
    for a, b in itertools.pairwise([goal, *steps]):
        assert float(np.linalg.norm(b[0] - a[0])) <= 0.002 + 1e-9
        assert angle_between(a[1], b[1]) <= 0.02 + 1e-9
