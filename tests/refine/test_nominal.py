"""The skill's nominal motion (refine/nominal.py ``nominal``) on its own: the tool goes
in straight lines from the initiation through the termination's via points to its
end, as one skill segment starting where the arm is; a line the arm cannot follow is
no segment. Real PyBullet (DIRECT) planning world of the Spot problem, the arm at the
chest's handle as OpenDrawer's initiation puts it."""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from worlds import open_world

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.refine.nominal import nominal
from tasp_cli.refine.settings import RefineSettings
from tasp_cli.refine.stepcontext import StepContext
from tasp_cli.world.kinematics import fk, ik
from tasp_cli.world.transforms import compose, pose_from


@pytest.fixture()
def ctx(spot_lp: LoadedProblem) -> Iterator[StepContext]:
    for w in open_world(spot_lp):
        w.set_positions(["base_x", "base_y", "base_yaw"], [-2.2, 0.0, math.pi])   # p_c1
        yield StepContext(w, spot_lp, RefineSettings())


def _at_handle(ctx: StepContext) -> tuple[np.ndarray, Any]:
    w = ctx.world
    start = compose(w.frame_pose("c1", "handle"), pose_from([0, 0, 0], [0.0, 0.0, math.pi]))
    sol = ik(w, "arm", start[0], start[1], 0.002, 0.02, np.random.default_rng(0),
             ignore=frozenset({"c1"}))
    assert sol.q is not None
    w.set_positions(w.group_joints("arm"), sol.q)
    return np.asarray(sol.q), start


def test_the_tool_goes_straight_through_the_via_points(ctx: StepContext) -> None:
    q0, start = _at_handle(ctx)
    via = [[-0.1, 0.0, 0.0], [-0.2, 0.0, 0.0]]
    end = compose(start, pose_from([-0.35, 0.0, 0.0]))
    seg, hit = nominal(ctx, "arm", q0, (start, None), end, via, [], np.random.default_rng(1))
    assert seg is not None and hit == []
    assert seg.kind == "skill" and seg.joint_names == tuple(ctx.world.group_joints("arm"))
    np.testing.assert_allclose(seg.positions[0], q0)
    tip = ctx.world.tip_link("arm")
    joints = ctx.world.group_joints("arm")
    pts = np.array([fk(ctx.world, tip, joints, q)[0] for q in seg.positions])
    # every point on the line from the start to the end (3 mm IK tolerance)
    axis = (end[0] - start[0]) / np.linalg.norm(end[0] - start[0])
    off = (pts - start[0]) - np.outer((pts - start[0]) @ axis, axis)
    assert float(np.max(np.linalg.norm(off, axis=1))) < 0.004
    np.testing.assert_allclose(pts[-1], end[0], atol=0.003)
    along = (pts - start[0]) @ axis                       # forward, never back
    assert np.all(np.diff(along) > -1e-3) and along[-1] == pytest.approx(0.35, abs=0.003)


def test_a_line_out_of_reach_is_no_segment(ctx: StepContext) -> None:
    q0, start = _at_handle(ctx)
    end = compose(start, pose_from([-2.5, 0.0, 0.0]))
    seg, _ = nominal(ctx, "arm", q0, (start, None), end, [], [], np.random.default_rng(1))
    assert seg is None
