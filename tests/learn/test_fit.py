"""The fit on synthetic demonstrations whose envelope is known (demo_helpers.py)."""

from __future__ import annotations

import math

import numpy as np
from demo_helpers import BASE, MOVE, TARGET, demos

from tasp_cli.learn.learner import LearnSettings, figures, learn, split
from tasp_cli.world.transforms import angle_between, rpy_to_quat

PARAMS = ["box", "other", "at"]


def test_the_reference_is_the_object_the_starts_agree_in() -> None:
    got = learn(demos(120, 0), "Push", PARAMS, ["arm"], LearnSettings())
    tip = got.fit.tip
    assert tip is not None
    assert tip.reference.param == "box" and tip.reference.frame is None
    assert tip.effector.group == "arm" and tip.effector.tool is None
    assert np.linalg.norm(tip.ball.xyz - np.array(TARGET[0])) < 0.003
    assert angle_between(tip.ball.quat, rpy_to_quat(TARGET[1])) < 0.02
    # a 3-D normal with sigma 4 mm: 95% within ~11.2 mm
    assert 0.008 < tip.ball.tol_xyz < 0.015


def test_coverage_holds_on_training_and_held_out_successes() -> None:
    s = LearnSettings(coverage=0.95)
    got = learn(demos(200, 0, seed=3), "Push", PARAMS, ["arm"], s)
    assert got.train.successes_inside / got.train.successes >= 0.95
    assert got.held_out.successes == 40
    assert got.held_out.successes_inside / got.held_out.successes >= 0.85


def test_failures_shrink_the_region_where_they_are() -> None:
    data = demos(150, 60, seed=1)
    plain = learn([d for d in data if d.success], "Push", PARAMS, ["arm"], LearnSettings())
    got = learn(data, "Push", PARAMS, ["arm"], LearnSettings())
    assert got.fit.tip is not None and plain.fit.tip is not None
    assert got.fit.tip.shrunk_by > 0
    a, b = got.fit.tip.ball, plain.fit.tip.ball
    # the failures lie at +y: the region shrinks or slides away from them, not elsewhere
    assert a.tol_xyz < b.tol_xyz or a.xyz[1] < b.xyz[1] - 1e-3
    before = figures([d for d in data if not d.success], plain.fit)
    after = got.train
    assert after.failures_outside / after.failures > before.failures_outside / before.failures
    # shrinking trades few successes for many failures
    assert after.successes_inside / after.successes > 0.75


def test_base_region_termination_and_sweep() -> None:
    got = learn(demos(150, 0, seed=2), "Push", PARAMS, ["arm"], LearnSettings(coverage=0.95))
    base = got.fit.base
    assert base is not None and base.param == "box"
    for axis, (lo, hi) in enumerate(BASE):
        assert lo - 0.01 <= base.box.lo[axis] < lo + 0.03
        assert hi - 0.03 < base.box.hi[axis] <= hi + 0.01
    term = got.fit.termination
    assert term is not None
    assert np.linalg.norm(term.xyz - np.array(MOVE)) < 0.003
    sweep = got.fit.sweep
    assert sweep is not None and sweep.param == "box"
    # the stroke is 0.3 m long: the boxes span it plus the margin at both ends
    lo = min(float(np.min(c - e / 2)) for e, c in sweep.boxes)
    hi = max(float(np.max(c + e / 2)) for e, c in sweep.boxes)
    assert hi - lo >= 0.3 + 2 * 0.01 - 1e-6
    assert sweep.hull_volume <= sweep.box_volume <= sweep.obb_volume + 1e-9


def test_split_is_seeded_and_stratified() -> None:
    data = demos(50, 20)
    a = split(data, 0.2, 7)
    b = split(data, 0.2, 7)
    assert [d.start.tips[0].xyz for d in a[1]] == [d.start.tips[0].xyz for d in b[1]]
    assert sum(not d.success for d in a[1]) == 4 and sum(d.success for d in a[1]) == 10


def test_one_demonstration_gets_the_smallest_tolerance_not_zero() -> None:
    got = learn(demos(1, 0), "Push", PARAMS, ["arm"], LearnSettings())
    assert got.fit.tip is not None
    assert got.fit.tip.ball.tol_xyz == 0.002 and math.isclose(got.fit.tip.ball.tol_rpy, 0.02)


def _arc(d, rng, end_noise: float, side: float = 1.0):
    """The demonstration with its tip swung along a quarter circle (radius 0.5 m, in
    its start frame; with ``side`` -1 it also dips up to 20 cm below the arc's plane on
    the way) instead of the straight stroke, ending off by end_noise."""
    from tasp_cli.demos.format import Demonstration
    from tasp_cli.world.transforms import as_pose, compose, pose_from

    start = as_pose(d.start.tips[0].xyz, d.start.tips[0].quat)
    angles = np.linspace(0.0, math.pi / 2, 12)
    dip = 0.2 if side < 0 else 0.0
    pts = [(0.5 * math.sin(a), 0.5 * (1 - math.cos(a)), -dip * math.sin(2 * a))
           for a in angles]
    sweep = [{"t": 0.1 * k, "tips": [{"group": "arm", "xyz": compose(start, pose_from(p))[0]
                                     .tolist(), "quat": list(d.start.tips[0].quat)}]}
             for k, p in enumerate(pts)]
    end = compose(start, pose_from(np.array(pts[-1]) + rng.normal(0, end_noise, 3)))
    data = d.model_dump()
    data["sweep"] = sweep
    data["end"]["tips"] = [{"group": "arm", "xyz": end[0].tolist(), "quat": end[1].tolist()}]
    return Demonstration.model_validate(data)


def test_a_bending_path_gets_via_points_and_boxes_along_it() -> None:
    rng = np.random.default_rng(4)
    data = [_arc(d, rng, 0.002) for d in demos(60, 0, seed=4)]
    got = learn(data, "Push", PARAMS, ["arm"], LearnSettings())
    assert got.fit.termination is not None
    assert np.linalg.norm(got.fit.termination.xyz - [0.5, 0.5, 0.0]) < 0.01
    assert len(got.fit.via) == 3
    # halfway along the arc's length: 45 degrees round, off the straight line by ~10 cm
    half = np.array([0.5 * math.sin(math.pi / 4), 0.5 * (1 - math.cos(math.pi / 4)), 0.0])
    assert np.linalg.norm(got.fit.via[1] - half) < 0.01
    assert got.fit.sweep is not None and len(got.fit.sweep.boxes) >= 2
    assert got.fit.sweep.box_volume < got.fit.sweep.obb_volume


def test_runs_that_take_different_paths_get_no_via_points() -> None:
    """Half the runs swing along the arc, half also dip 20 cm on the way (as a wipe's
    rows and lifts are laid out anew each run): their mean path is no path any run took,
    so no via point is written; the sweep keeps the room both need."""
    rng = np.random.default_rng(5)
    data = [_arc(d, rng, 0.002, side=1.0 if k % 2 else -1.0)
            for k, d in enumerate(demos(60, 0, seed=5))]
    got = learn(data, "Push", PARAMS, ["arm"], LearnSettings())
    assert got.fit.termination is not None
    assert got.fit.via == []
    assert got.fit.sweep is not None


def test_an_end_the_start_does_not_set_gets_no_termination() -> None:
    rng = np.random.default_rng(6)
    data = [_arc(d, rng, 0.08) for d in demos(60, 0, seed=6)]
    got = learn(data, "Push", PARAMS, ["arm"], LearnSettings())
    assert got.fit.termination is None and got.fit.via == []
    assert any("no termination written" in n for n in got.fit.notes)
