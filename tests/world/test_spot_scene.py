"""The shipped Spot geometry does what the task needs (problems/spot_erase_board.yaml):
the open door d1 blocks every base pose of Erase's envelope in front of the board b1,
while the places at the cabinet and at the door's room-B side stay usable, and with
the door closed the robot can erase."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.manifest.model import Initiation
from tasp_cli.world.kinematics import base_and_arm_ik, base_grid, ik, tool_pose
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import angle_between, compose, invert, pose_from

BIND = {"$board": "b1", "$eraser": "e1"}  # Erase(b1, e1)


def _erase(lp: LoadedProblem) -> Initiation:
    return lp.manifest.model.skills["Erase"].envelope.initiation


def _hold_eraser(w: World, lp: LoadedProblem) -> tuple[np.ndarray, np.ndarray]:
    """Attach e1 with the manifest's Pick grasp; returns the tip pose in e1's frame."""
    g = lp.manifest.model.skills["Pick"].grasps.poses[0]
    tip_in_e1 = pose_from(g.xyz, g.rpy)
    w.attach("e1", "arm", invert(tip_in_e1))
    return tip_in_e1


def test_open_door_blocks_every_erase_base_pose(spot: World, spot_lp: LoadedProblem) -> None:
    base = spot.group_joints("base")
    grid = base_grid(spot, _erase(spot_lp).base, BIND, n=(7, 7, 7))
    spot.set_model("d1", "open")
    freed = 0
    for pose in grid:
        blame = spot.checker.blame(base, pose)
        assert not blame.free, pose
        assert blame.blocking == ("d1",) and blame.sufficient == ("d1",), pose
        assert blame.fixed == () and not blame.self_collision, pose
        assert {c.link_b for c in blame.contacts} == {"open.shape0"}
        freed += blame.frees.get("d1") == ("closed",)
    # closing the door frees (nearly) all of them: the door is the obstruction
    assert freed >= 0.85 * len(grid)


@pytest.mark.parametrize("place", ["p_f1", "p_d1_b"])
def test_places_in_room_b_stay_free_with_the_door_open(spot: World, spot_lp: LoadedProblem,
                                                       place: str) -> None:
    base = spot.group_joints("base")
    spot.set_model("d1", "open")
    pose = spot_lp.model.places[place].base
    assert spot.checker.blame(base, pose).free
    spot.set_positions(base, pose)
    rng = np.random.default_rng(0)
    if place == "p_d1_b":  # CloseDoor's initiation: the open model's handle frame
        tip = spot_lp.manifest.model.skills["CloseDoor"].envelope.initiation.tip
        target = spot.pose_in("d1", tip.xyz, tip.rpy, frame=tip.frame)
        tol = tip.tol
    else:  # the held eraser 2 cm above the cabinet's top surface
        tip_in_e1 = _hold_eraser(spot, spot_lp)
        surface = spot_lp.model.objects["f1"].surface
        half = spot_lp.model.objects["e1"].shape.box[2] / 2
        e1 = spot.pose_in("f1", np.add(surface.xyz, (0.0, 0.0, half + 0.02)))
        target = compose(e1, tip_in_e1)
        tol = spot_lp.manifest.model.skills["Pick"].grasps.tol
    r = ik(spot, "arm", *target, tol.xyz, tol.rpy, rng)
    assert r.ok, r
    arm = spot.group_joints("arm")
    assert spot.checker.is_valid(arm, r.q)
    spot.set_positions(arm, r.q)
    tip = tool_pose(spot, "arm")
    assert np.linalg.norm(tip[0] - target[0]) <= tol.xyz
    assert angle_between(tip[1], target[1]) <= tol.rpy


def test_erase_is_feasible_with_the_door_closed(spot: World, spot_lp: LoadedProblem) -> None:
    init = _erase(spot_lp)
    _hold_eraser(spot, spot_lp)
    tip = init.tip
    target = spot.pose_in("b1", tip.xyz, tip.rpy)
    tool = (BIND[tip.tool.object], tip.tool.frame)
    rng = np.random.default_rng(0)
    with spot.checker.allowed([("e1", "b1")]):  # force control presses the felt on the board
        r = base_and_arm_ik(spot, init.base, "arm", *target, tip.tol.xyz, tip.tol.rpy, rng,
                            resolve=BIND, tool=tool, max_bases=10)
        assert r.ok, r
        base, arm = spot.group_joints("base"), spot.group_joints("arm")
        assert spot.checker.is_valid(base + arm, np.concatenate([r.base, r.q]))
    # the base pose is in the envelope: in front of the board, facing it
    bx, by, _ = spot.object_pose("b1")[0]
    dist = r.base[1] - by   # the board faces +y
    assert 0.75 - 1e-9 <= dist <= 0.95 + 1e-9 and abs(r.base[0] - bx) <= 0.15 + 1e-9
    facing = math.atan2(by - r.base[1], bx - r.base[0])
    assert abs(math.remainder(r.base[2] - facing, 2 * math.pi)) <= 0.2 + 1e-9
    face = tool_pose(spot, "arm", tool)
    assert np.linalg.norm(face[0] - target[0]) <= tip.tol.xyz
    assert angle_between(face[1], target[1]) <= tip.tol.rpy
    # the felt is on the board: without the allowance e1 touches b1, and nothing else does
    assert {(c.body_a, c.body_b) for c in spot.checker.contacts()} == {("e1", "b1")}
