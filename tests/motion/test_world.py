"""The motion layer on the shipped worlds: navigation through d1, the Spot arm at the
board, the free iiwa arm to the knife while the other holds the jar, the whole body."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tasp_cli.motion import envelope as env
from tasp_cli.motion.bind import ik_goals, navigate_base, plan_joints
from tasp_cli.motion.navigate import NavSettings
from tasp_cli.motion.planner import PlannerSettings
from tasp_cli.motion.result import PlanStatus

READY = [0.0, -1.14, 2.25, 0.0, -1.11, 0.0]
ROOT = Path(__file__).resolve().parents[2]


def _planning_step(world, group: str) -> float:
    """The checking step the planner used (PlannerSettings.step's default)."""
    from tasp_cli.motion.bind import bind
    from tasp_cli.motion.ompl_backend import default_step

    return default_step(bind(world, group).space)


def _room_b(spot_lp) -> np.ndarray:
    return np.array(spot_lp.model.places["p_d1_b"].base)


def test_closed_door_no_path_blames_d1(spot, spot_lp) -> None:
    r = navigate_base(spot, _room_b(spot_lp), seed=1)
    assert r.status is PlanStatus.NO_PATH
    assert r.blame == ("d1",) and "d1" in r.bounding
    assert len(r.cells) and np.all(np.abs(r.cells[:, 0]) < 1.0)    # at the doorway
    assert r.stats.plan_time < 2.0


def test_open_door_path_goes_through_the_doorway(spot, spot_lp, densely_free) -> None:
    spot.set_model("d1", "open")
    base = spot.group_joints("base")
    start = spot.get_positions(base)
    r = navigate_base(spot, _room_b(spot_lp), seed=1)
    assert r.status is PlanStatus.SOLVED
    assert np.allclose(spot.get_positions(base), start)      # the robot did not move
    assert np.array_equal(r.path[0], start)
    dense = np.vstack([np.linspace(a, b, 100) for a, b in zip(r.path[:-1], r.path[1:],
                                                               strict=True)])
    at_wall = dense[np.abs(dense[:, 0]) < 0.1]
    assert len(at_wall) and np.all(np.abs(at_wall[:, 1]) < 0.45)
    assert densely_free(spot, base, r.path, NavSettings().step / 10)
    traj = r.trajectory
    assert traj is not None and traj.joint_names == tuple(base)
    speed = np.abs(np.diff(traj.positions, axis=0)) / np.maximum(
        np.diff(traj.time_from_start), 1e-12)[:, None]
    assert np.all(speed <= spot.velocity_limits(base) + 1e-9)


def _hold_eraser_at_board(spot, spot_lp):
    from tasp_cli.world.transforms import invert, pose_from

    spot.set_positions(spot.group_joints("base"), spot_lp.model.places["p_b1"].base)
    g = spot_lp.manifest.model.skills["Pick"].grasps.poses[0]
    spot.attach("e1", "arm", invert(pose_from(g.xyz, g.rpy)))
    m = spot_lp.manifest.model
    return env.resolve_tip(spot, m, m.skills["Erase"].envelope.initiation.tip,
                           {"$board": "b1", "$eraser": "e1", "$at": "p_b1"})


def test_spot_arm_reaches_the_erase_envelope(spot, spot_lp, densely_free) -> None:
    from tasp_cli.world.kinematics import tool_pose
    from tasp_cli.world.transforms import angle_between

    goal = _hold_eraser_at_board(spot, spot_lp)
    arm = spot.group_joints("arm")
    with spot.checker.allowed([("e1", "b1")]):        # the felt presses on the board
        goals, _ = ik_goals(spot, "arm", goal.pos, goal.quat, seed=3, tol_xyz=goal.tol_xyz,
                            tol_rpy=goal.tol_rpy, tool=goal.tool)
        assert goals
        r = plan_joints(spot, "arm", goals, seed=3)
        assert r.solved, r.message
        assert densely_free(spot, arm, r.path, _planning_step(spot, "arm") / 10)
        spot.set_positions(arm, r.path[-1])
        pos, quat = tool_pose(spot, "arm", goal.tool)
    assert np.linalg.norm(pos - goal.pos) <= goal.tol_xyz
    assert angle_between(quat, goal.quat) <= goal.tol_rpy


def _hold_jar(bimanual, lp) -> None:
    """The right hand grasps j0 with the first grasp of the set that IK reaches."""
    from tasp_cli.world.kinematics import ik

    m = lp.manifest.model
    for jt in env.grasp_goals(bimanual, m, m.skills["Grasp"].grasps,
                              {"$obj": "j0", "$hand": "right"}):
        with bimanual.checker.grasping("j0", "right"):
            r = ik(bimanual, "right", *jt.pose, 0.005, 0.05, np.random.default_rng(0))
        if r.ok and _knife_goals(bimanual, lp, r.q, jt):
            return
    pytest.fail("no grasp of the jar leaves the knife reachable")


def _knife_goals(bimanual, lp, q_right, jar_grasp) -> list[np.ndarray]:
    m = lp.manifest.model
    snap = bimanual.snapshot()
    bimanual.set_positions(bimanual.group_joints("right"), q_right)
    bimanual.attach("j0", "right", jar_grasp.grasp)
    goals = []
    for tg in env.grasp_goals(bimanual, m, m.skills["Grasp"].grasps,
                              {"$obj": "k0", "$hand": "left"}):
        with _grasping_knife(bimanual):
            sols, _ = ik_goals(bimanual, "left", *tg.pose, seed=1, tol_xyz=tg.tol_xyz,
                               tol_rpy=tg.tol_rpy, count=1, tries=2)
        goals += sols
    if not goals:
        bimanual.restore(snap)
    return goals


def _grasping_knife(bimanual):
    """Grasping k0: the left hand may touch it, and the fingertips the table top (the
    knife handle is 3 cm thin, so the fingers close next to it, in the padding)."""
    fingers = [(link, "table") for link in bimanual.hand_links("left") if "finger" in link]
    return bimanual.checker.allowed([*(("k0", h) for h in bimanual.hand_links("left")),
                                     *fingers])


def test_free_arm_plans_to_the_knife_while_the_other_holds_the_jar(bimanual, bimanual_lp,
                                                                   densely_free) -> None:
    _hold_jar(bimanual, bimanual_lp)
    assert bimanual.attached() == {"j0": "right"}
    left = bimanual.group_joints("left")
    home = np.array([bimanual.named_configuration("home")[j] for j in left])
    with _grasping_knife(bimanual):
        goals = _knife_goals_now(bimanual, bimanual_lp)
        r = plan_joints(bimanual, "left", goals, seed=5, start=home)
        assert r.solved, r.message
        assert densely_free(bimanual, left, r.path, _planning_step(bimanual, "left") / 10)
        assert bimanual.checker.is_valid(left, r.path[-1])
    assert any(np.allclose(r.path[-1], g) for g in goals)
    assert bimanual.object_pose("j0")[0][2] > 0.7        # the jar is still in the hand


def _knife_goals_now(bimanual, lp) -> list[np.ndarray]:
    m = lp.manifest.model
    goals = []
    for tg in env.grasp_goals(bimanual, m, m.skills["Grasp"].grasps,
                              {"$obj": "k0", "$hand": "left"}):
        sols, _ = ik_goals(bimanual, "left", *tg.pose, seed=1, tol_xyz=tg.tol_xyz,
                           tol_rpy=tg.tol_rpy, count=1, tries=2)
        goals += sols
    assert goals
    return goals


def test_whole_body_plans_base_and_arm_together(spot, spot_lp) -> None:
    joints = spot.group_joints("base") + spot.group_joints("arm")
    start = spot.get_positions(joints)
    goal = np.array([*spot_lp.model.places["p_d1_a"].base, *READY])
    goal[2] = math.pi / 2
    cfg = PlannerSettings(try_direct=False)
    r = plan_joints(spot, ["base", "arm"], goal, seed=2, settings=cfg)
    assert r.solved, r.message
    assert r.joint_names == tuple(joints)
    assert np.allclose(r.path[0], start) and np.allclose(r.path[-1], goal)
    for a, b in zip(r.path[:-1], r.path[1:], strict=True):
        for t in np.linspace(0, 1, 60):
            q = a + t * (b - a)
            q[2] = a[2] + t * (((b[2] - a[2]) + math.pi) % (2 * math.pi) - math.pi)
            assert spot.checker.is_valid(joints, q)


def test_invalid_goal_names_the_obstacle(spot, spot_lp) -> None:
    r = navigate_base(spot, [0.0, 1.5, 0.0], seed=1)          # inside the middle wall
    assert r.status is PlanStatus.INVALID_GOAL and "wall_mid_north" in r.blame
    r = plan_joints(spot, "arm", [0.0, 0.5236, 0.0, 0.0, 0.0, 0.0], seed=1)  # into the body
    assert r.status is PlanStatus.INVALID_GOAL and "spot" in r.blame


def test_ompl_se2_navigation_is_an_alternative(spot, spot_lp, densely_free) -> None:
    r = navigate_base(spot, np.array(spot_lp.model.places["p_c1"].base), seed=4,
                      method="ompl")
    assert r.solved and r.stats.planner == "RRTConnect"
    assert densely_free(spot, spot.group_joints("base"), r.path,
                        _planning_step(spot, "base") / 10)


def test_plan_to_pose_uses_ik_goals_and_reports_unreachable_poses(spot, spot_lp) -> None:
    from tasp_cli.motion.bind import plan_to_pose
    from tasp_cli.world.kinematics import fk

    arm = spot.group_joints("arm")
    pos, quat = fk(spot, "gripper_tip", arm, READY)
    r = plan_to_pose(spot, "arm", pos, quat, seed=1)
    assert r.solved and r.path.shape[1] == len(arm)
    end = fk(spot, "gripper_tip", arm, r.path[-1])
    assert np.linalg.norm(end[0] - pos) <= 0.01
    far = plan_to_pose(spot, "arm", pos + np.array([5.0, 0.0, 0.0]), quat, seed=1)
    assert far.status is PlanStatus.INVALID_GOAL and "IK" in far.message


def test_iiwa_arm_around_a_pillar_is_free_at_ten_times_finer(tmp_path, densely_free) -> None:
    """A planned (not straight) path: a pillar stands in the right hand's sweep."""
    from tasp_cli.manifest.load import load_problem
    from tasp_cli.world.scene import World

    text = (ROOT / "problems" / "bimanual_peanut_butter.yaml").read_text()
    text = text.replace("manifest: ../manifests/bimanual.yaml",
                        f"manifest: {ROOT / 'manifests' / 'bimanual.yaml'}")
    text = text.replace("\nobjects:\n", "\nobjects:\n  pillar: {shape: {box: [0.12, 0.12, 1.0]},"
                        " pose: {xyz: [0.72, -0.45, 1.25]}}\n", 1)
    (tmp_path / "pillar.yaml").write_text(text)
    with World.from_problem(load_problem(tmp_path / "pillar.yaml")) as w:
        right = w.group_joints("right")
        home = w.get_positions(right)
        goal = home.copy()
        goal[0] -= 1.2
        assert w.checker.first_collision(right, home, goal, step=0.01) is not None
        for seed in (1, 2):
            r = plan_joints(w, "right", goal, seed=seed, start=home)
            assert r.solved and r.stats.iterations > 0 and len(r.path) > 2
            assert densely_free(w, right, r.path, _planning_step(w, "right") / 10)
            assert r.stats.length < r.stats.raw_length
