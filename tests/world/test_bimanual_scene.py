"""The bimanual geometry: with the jar held by one hand, the other arm's straight
joint-space path from ``home`` to a grasp of the knife runs through the arm holding the
jar, so it needs a planned path (that half belongs to tests/motion).

The property is checked on the shipped robot, manifest and objects, in the layout it
was specified for: the knife on the far left (y = +0.4), the jar held by the left hand
from above, the right arm reaching across. The shipped problem now puts the knife on
the right and grasps the jar from the side with the right hand; in that layout the left
hand finds no collision-free grasp of the knife at all (the last test, expected to fail
until the layout changes).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.world.kinematics import ik
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import PoseT, compose, pose_from


def _grasps(w: World, lp: LoadedProblem, obj: str) -> list[PoseT]:
    """The manifest's Grasp tip poses for ``obj`` in the world: each pose in the object's
    grasp frame (if it has one), with its symmetric alternatives about that frame's z."""
    gs = lp.manifest.model.skills["Grasp"].grasps
    frame = w.object_pose(obj)
    if gs.frame is not None and gs.frame in w.frames(obj):
        frame = compose(frame, w.frame_local(obj, gs.frame))
    n = gs.symmetry.count
    return [compose(compose(frame, pose_from((0, 0, 0), (0, 0, 2 * math.pi * k / n))),
                    pose_from(g.xyz, g.rpy)) for g in gs.poses for k in range(n)]


def _hold_jar_from_above(w: World, lp: LoadedProblem, hand: str) -> None:
    """``hand`` grasps j0 from above, the tip 1.5 cm below the lid's top, and holds it
    where it stands."""
    lid_top = max(s.xyz[2] + s.cylinder.length / 2
                  for s in lp.model.objects["j0"].models[w.model_of("j0")].shapes)
    down = pose_from((0, 0, 0), (math.pi, 0, 0))[1]
    target = compose(w.object_pose("j0"), ((0.0, 0.0, lid_top - 0.015), down))
    with w.checker.grasping("j0", hand):
        r = ik(w, hand, *target, 0.005, 0.05, np.random.default_rng(0))
    assert r.ok, r
    w.set_positions(w.group_joints(hand), r.q)
    w.attach("j0", hand)
    assert w.checker.contacts() == []


def _reach(w: World, lp: LoadedProblem, hand: str, obj: str, seed: int,
           restarts: int = 20) -> np.ndarray | None:
    tol = lp.manifest.model.skills["Grasp"].grasps.tol
    rng = np.random.default_rng(seed)
    for target in _grasps(w, lp, obj):
        with w.checker.grasping(obj, hand):
            r = ik(w, hand, *target, tol.xyz, tol.rpy, rng, max_restarts=restarts)
        if r.ok:
            return r.q
    return None


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_straight_path_to_the_knife_hits_the_arm_holding_the_jar(
        bimanual: World, bimanual_lp: LoadedProblem, seed: int) -> None:
    k = bimanual.object_pose("k0")
    bimanual.set_object_pose("k0", [k[0][0], 0.4, k[0][2]], k[1])  # the far left
    _hold_jar_from_above(bimanual, bimanual_lp, "left")
    right = bimanual.group_joints("right")
    home = bimanual.named_configuration("home")
    start = np.array([home[j] for j in right])
    assert bimanual.checker.is_valid(right, start)
    goal = _reach(bimanual, bimanual_lp, "right", "k0", seed)
    assert goal is not None
    hit = bimanual.checker.first_collision(right, start, goal, step=0.01)
    assert hit is not None
    t, contacts = hit
    assert 0.0 < t < 1.0
    robot = bimanual.robot_name
    arm_pairs = {(c.link_a, c.link_b) for c in contacts if c.body_a == c.body_b == robot}
    assert arm_pairs, contacts
    for a, b in arm_pairs:  # a left-arm link against a right-arm link
        assert a.startswith("left_link_") and b.startswith("right_link_"), (a, b)
    assert {c.body_b for c in contacts} <= {robot, "j0"}


@pytest.mark.xfail(reason="shipped layout: with j0 in the right hand (side grasp), the left "
                   "hand has no collision-free grasp of k0 at y = -0.4", strict=False)
def test_shipped_layout_left_hand_reaches_the_knife(bimanual: World,
                                                   bimanual_lp: LoadedProblem) -> None:
    """As the shipped problem's header describes it: the right hand holds the jar with the
    manifest's grasp, and the left arm reaches for the knife across it."""
    jar = _reach(bimanual, bimanual_lp, "right", "j0", 0)
    assert jar is not None
    bimanual.set_positions(bimanual.group_joints("right"), jar)
    bimanual.attach("j0", "right")
    assert _reach(bimanual, bimanual_lp, "left", "k0", 0, restarts=6) is not None
