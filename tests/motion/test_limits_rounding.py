"""A configuration planned at a joint limit and read back from a bundle (positions
rounded to 1e-6) may lie a fraction of a micro-radian past the limit: the planner treats
it as at the limit. Further out it is still out of bounds."""

from __future__ import annotations

import numpy as np

from tasp_cli.motion.planner import MotionProblem, plan_motion
from tasp_cli.motion.result import PlanStatus
from tasp_cli.motion.space import JointSpace

LIMIT = 2.96705972839          # the iiwa's j1/j3/j5 limit, as in its URDF
SPACE = JointSpace(("a", "b"), np.array([-LIMIT, -1.0]), np.array([LIMIT, 1.0]))


def problem() -> MotionProblem:
    return MotionProblem(space=SPACE, is_valid=lambda q: True, velocity=np.ones(2))


def test_a_rounded_limit_is_the_limit() -> None:
    start = np.array([round(-LIMIT, 6), 0.0])          # -2.96706: 2.7e-7 past the limit
    assert start[0] < -LIMIT
    r = plan_motion(problem(), start, np.array([0.0, 0.5]), seed=1)
    assert r.status is PlanStatus.SOLVED
    assert r.path[0][0] == -LIMIT and np.all(r.path[:, 0] >= -LIMIT)
    r = plan_motion(problem(), np.array([0.0, 0.0]), np.array([round(LIMIT, 6), 1.0]), seed=1)
    assert r.status is PlanStatus.SOLVED and r.path[-1][0] == LIMIT


def test_past_the_rounding_is_out_of_bounds() -> None:
    r = plan_motion(problem(), np.array([-LIMIT - 1e-5, 0.0]), np.array([0.0, 0.5]), seed=1)
    assert r.status is PlanStatus.INVALID_START and "a" in r.message
    assert SPACE.snap(np.array([1.0 + 2e-6, 0.0]), 1e-6)[0] == 1.0 + 2e-6
