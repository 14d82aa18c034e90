"""IK, FK and base sampling: tolerances, limits, tool frames, determinism."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.world.kinematics import (
    IKStatus,
    base_grid,
    fk,
    ik,
    region_frame,
    sample_base,
    tool_pose,
)
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import angle_between, compose, invert, pose_from, rpy_to_quat

ROOT = Path(__file__).resolve().parents[2]


def _reachable_targets(w: World, group: str, n: int, seed: int) -> list[tuple]:
    """Tip poses of random collision-free configurations: reachable by construction."""
    joints = w.group_joints(group)
    lo, hi = w.joint_limits(joints)
    rng, out, snap = np.random.default_rng(seed), [], w.snapshot()
    while len(out) < n:
        q = rng.uniform(lo, hi)
        if w.checker.is_valid(joints, q):
            out.append(fk(w, w.tip_link(group), joints, q))
    w.restore(snap)
    return out


@pytest.mark.parametrize(("which", "group"), [("spot", "arm"), ("bimanual", "left")])
def test_ik_solutions_are_within_tolerance_limits_and_free(which: str, group: str,
                                                           request: pytest.FixtureRequest,
                                                           ) -> None:
    w: World = request.getfixturevalue(which)
    joints = w.group_joints(group)
    others = [j for j in w.movable_joints() if j not in joints]
    fixed_before = w.get_positions(others)
    lo, hi = w.joint_limits(joints)
    targets = _reachable_targets(w, group, 12, seed=1)
    rng = np.random.default_rng(0)
    solved = 0
    for pos, quat in targets:
        before = w.snapshot()
        r = ik(w, group, pos, quat, 0.005, 0.05, rng)
        assert w.snapshot() == before  # IK leaves the world as it found it
        if not r.ok:
            assert r.q is None and r.status in (IKStatus.UNREACHABLE, IKStatus.COLLISION)
            continue
        solved += 1
        assert np.all(r.q >= lo) and np.all(r.q <= hi)
        tip = fk(w, w.tip_link(group), joints, r.q)
        assert np.linalg.norm(tip[0] - pos) <= 0.005 and r.error_pos <= 0.005
        assert angle_between(tip[1], quat) <= 0.05 and r.error_rot <= 0.05
        assert w.checker.is_valid(joints, r.q)
        assert w.get_positions(others) == pytest.approx(fixed_before)  # base, other arm
    assert solved >= 10


def test_ik_position_only_and_unreachable(spot: World) -> None:
    rng = np.random.default_rng(0)
    arm = spot.group_joints("arm")
    target = np.array([-0.8, 2.3, 0.9])  # 0.7 m ahead of the shoulder, to the left
    r = ik(spot, "arm", target, rpy_to_quat([0, 0, 3.0]), 0.005, math.pi, rng)
    assert r.ok
    assert np.linalg.norm(fk(spot, "gripper_tip", arm, r.q)[0] - target) <= 0.005
    far = ik(spot, "arm", [3.0, 2.0, 0.9], [0, 0, 0, 1], 0.01, 0.1, rng, max_restarts=4)
    assert far.status is IKStatus.UNREACHABLE and far.q is None and far.attempts == 4
    assert far.error_pos > 1.0


def test_ik_for_a_tool_frame_on_a_held_object(spot: World, spot_lp: LoadedProblem) -> None:
    g = spot_lp.manifest.model.skills["Pick"].grasps.poses[0]
    grasp = invert(pose_from(g.xyz, g.rpy))
    spot.attach("e1", "arm", grasp)
    target = (np.array([-0.85, 2.0, 0.75]), rpy_to_quat([0.0, 0.0, 0.0]))  # face forward
    r = ik(spot, "arm", *target, 0.005, 0.05, np.random.default_rng(2), tool=("e1", "face"))
    assert r.ok
    spot.set_positions(spot.group_joints("arm"), r.q)
    face = compose(spot.object_pose("e1"), spot.frame_local("e1", "face"))
    assert np.linalg.norm(face[0] - target[0]) <= 0.005
    assert angle_between(face[1], target[1]) <= 0.05
    via = tool_pose(spot, "arm", ("e1", "face"))
    assert via[0] == pytest.approx(face[0], abs=1e-6)
    with pytest.raises(ValueError, match="does not hold"):
        ik(spot, "arm", *target, 0.005, 0.05, np.random.default_rng(2), tool=("c1", "handle"))


def _solve_series(w: World, seed: int) -> list[list[float]]:
    """IK on a few targets, each from a seed configuration drawn from the Generator (the
    7-DoF arm is redundant, so the seed decides which solution comes out)."""
    rng = np.random.default_rng(seed)
    lo, hi = w.joint_limits(w.group_joints("left"))
    out = []
    for pos, quat in _reachable_targets(w, "left", 4, seed=7):
        r = ik(w, "left", pos, quat, 0.005, 0.05, rng, seed=rng.uniform(lo, hi))
        out.append(r.q.tolist() if r.ok else [])
    return out


def test_ik_is_deterministic_across_worlds(bimanual_lp: LoadedProblem) -> None:
    with World.from_problem(bimanual_lp) as a:
        start = a.snapshot()
        first = _solve_series(a, 5)
        with World.from_problem(bimanual_lp) as b:  # a second world, busy meanwhile
            b.set_positions(b.group_joints("right"), [0.5] * 7)
            _solve_series(b, 9)
            assert _solve_series(a, 5) == first
            b.restore(start)
            assert _solve_series(b, 5) == first
    assert all(first) and _solve_series_fresh(bimanual_lp, 6) != first


def _solve_series_fresh(lp: LoadedProblem, seed: int) -> list[list[float]]:
    with World.from_problem(lp) as w:
        return _solve_series(w, seed)


SCRIPT = f"""
import sys
sys.path.insert(0, {str(Path(__file__).parent)!r})
from test_kinematics import _solve_series_fresh
from tasp_cli.manifest.load import load_problem
lp = load_problem({str(ROOT / 'problems' / 'bimanual_peanut_butter.yaml')!r})
print(repr(_solve_series_fresh(lp, 5)))
"""


@pytest.mark.slow   # fresh processes with other hash seeds; across worlds is tested above
def test_ik_is_deterministic_across_processes(bimanual_lp: LoadedProblem) -> None:
    here = repr(_solve_series_fresh(bimanual_lp, 5))
    for hashseed in ("0", "4242"):
        env = {**os.environ, "PYTHONHASHSEED": hashseed}
        out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                             env=env, check=True, timeout=120)
        assert out.stdout.strip() == here


def test_sample_base_stays_in_the_region(spot: World, spot_lp: LoadedProblem) -> None:
    region = spot_lp.manifest.model.skills["Erase"].envelope.initiation.base
    resolve = {"$board": "b1"}
    x0, y0, yaw0 = region_frame(spot, region, resolve)
    board = spot.object_pose("b1")[0]
    draws = [sample_base(spot, region, np.random.default_rng(s), resolve) for s in range(40)]
    for x, y, yaw in draws:
        dx, dy = x - x0, y - y0  # into the board's frame
        bx = math.cos(yaw0) * dx + math.sin(yaw0) * dy
        by = -math.sin(yaw0) * dx + math.cos(yaw0) * dy
        assert 0.75 - 1e-9 <= bx <= 0.95 + 1e-9 and -0.15 - 1e-9 <= by <= 0.15 + 1e-9
        facing = math.atan2(board[1] - y, board[0] - x)
        assert abs(math.remainder(yaw - facing, 2 * math.pi)) <= 0.2 + 1e-9
    again = sample_base(spot, region, np.random.default_rng(3), resolve)
    assert np.array_equal(again, draws[3])
    grid = base_grid(spot, region, resolve, n=(3, 4, 5))
    assert grid.shape == (60, 3)
    with pytest.raises(ValueError, match="skill parameter"):
        sample_base(spot, region, np.random.default_rng(0))
