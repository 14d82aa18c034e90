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
