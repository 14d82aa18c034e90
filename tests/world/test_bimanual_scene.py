"""The shipped bimanual geometry (problems/bimanual_peanut_butter.yaml): with the jar held
by the left hand, the right arm's straight joint-space path from ``home`` to a grasp of
the knife runs through the left arm, so the right arm needs a planned path (that half
of the story belongs to tests/motion)."""

from __future__ import annotations

import numpy as np
import pytest

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.world.kinematics import ik
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import compose, pose_from


def _grasp_from_above(lp: LoadedProblem) -> tuple[np.ndarray, np.ndarray]:
    """The manifest's Grasp pose: the tip pose in the object's frame."""
    g = lp.manifest.model.skills["Grasp"].grasps.poses[0]
    return pose_from(g.xyz, g.rpy)


def _hold_jar(w: World, lp: LoadedProblem) -> None:
    """The left hand grasps j0 from above at its lid (the jar's frame is its bottom, so
    the manifest pose, at the origin, would put the fingers into the table) and holds
    it where it stands."""
    above = _grasp_from_above(lp)
    lid_top = max(s.xyz[2] + s.cylinder.length / 2 for s in lp.model.objects["j0"].models[
        w.model_of("j0")].shapes)
    target = compose(w.object_pose("j0"), ((0.0, 0.0, lid_top - 0.015), above[1]))
    with w.checker.grasping("j0", "left"):
        r = ik(w, "left", *target, 0.005, 0.05, np.random.default_rng(0))
    assert r.ok, r
    w.set_positions(w.group_joints("left"), r.q)
    w.attach("j0", "left")
    assert w.checker.contacts() == []


def _reach_knife(w: World, lp: LoadedProblem, seed: int) -> np.ndarray:
    """IK for the right hand at the knife's grasp from above. The fingertips then end at
    the table top, inside its padding: that contact belongs to grasping a flat object."""
    target = compose(w.object_pose("k0"), _grasp_from_above(lp))
    tol = lp.manifest.model.skills["Grasp"].grasps.tol
    fingers = [(link, "table") for link in w.hand_links("right") if "finger" in link]
    with w.checker.grasping("k0", "right"), w.checker.allowed(fingers):
        r = ik(w, "right", *target, tol.xyz, tol.rpy, np.random.default_rng(seed),
               max_restarts=40)
    assert r.ok, r
    return r.q


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_straight_path_to_the_knife_hits_the_arm_holding_the_jar(
        bimanual: World, bimanual_lp: LoadedProblem, seed: int) -> None:
    _hold_jar(bimanual, bimanual_lp)
    right = bimanual.group_joints("right")
    home = bimanual.named_configuration("home")
    start = np.array([home[j] for j in right])
    assert bimanual.checker.is_valid(right, start)
    goal = _reach_knife(bimanual, bimanual_lp, seed)
    hit = bimanual.checker.first_collision(right, start, goal, step=0.01)
    assert hit is not None
    t, contacts = hit
    assert 0.0 < t < 1.0
    arm_pairs = {(c.link_a, c.link_b) for c in contacts
                 if c.body_a == c.body_b == bimanual.robot_name}
    assert arm_pairs, contacts
    for a, b in arm_pairs:  # a left-arm link against a right-arm link, nothing else
        assert a.startswith("left_link_") and b.startswith("right_link_"), (a, b)
    assert {c.body_b for c in contacts} <= {bimanual.robot_name, "j0"}
