"""Collision checking: the ACM, held objects, contact reports, ignore/allow, blame."""

from __future__ import annotations

import numpy as np
import pytest

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.world.collision import Contact
from tasp_cli.world.kinematics import ik
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import compose, invert, pose_from

READY = [0.0, -1.14, 2.25, 0.0, -1.11, 0.0]


def _fields(c: Contact) -> tuple[str, str, str, str, float]:
    return (c.body_a, c.link_a, c.body_b, c.link_b, c.depth)


@pytest.mark.parametrize("which", ["spot", "bimanual"])
def test_start_and_named_configurations_are_free(which: str,
                                                 request: pytest.FixtureRequest) -> None:
    w: World = request.getfixturevalue(which)
    assert w.checker.contacts() == []
    for name in w.problem.manifest.model.robot.configurations:
        conf = w.named_configuration(name)
        assert w.checker.is_valid(list(conf), list(conf.values())), name


def test_self_collision_is_reported_with_links(spot: World) -> None:
    arm = spot.group_joints("arm")
    assert not spot.checker.is_valid(arm, [0.0, 0.5236, 0.0, 0.0, 0.0, 0.0])  # into the body
    pairs = {(c.link_a, c.link_b) for c in spot.checker.contacts() if c.body_b == "spot"}
    assert ("body", "arm_link_sh1") in pairs
    assert all(c.depth > 0 for c in spot.checker.contacts())
    assert spot.checker.is_valid(arm, READY)


def test_acm_allows_only_designed_contacts(bimanual: World) -> None:
    """Adjacent links and the closed fingers may touch; the two arms may not."""
    pairs = bimanual.pairs
    link = bimanual.rb.link
    r = bimanual.robot
    assert pairs.allowed((r, link("left_link_3")), (r, link("left_link_4")))
    assert pairs.allowed((r, link("left_finger_l_link")), (r, link("left_finger_r_link")))
    assert not pairs.allowed((r, link("left_link_3")), (r, link("left_link_5")))
    assert not pairs.allowed((r, link("left_link_7")), (r, link("right_link_7")))
    assert pairs.allowed((bimanual.body_of("j0"), -1), (bimanual.body_of("table"), -1))


def test_held_object_is_carried_and_collides_with_the_world(spot: World,
                                                            spot_lp: LoadedProblem) -> None:
    """e1 held 10 cm in front of the tip, pointing down over the cabinet: free; lowered
    into its top, e1 and only e1 touches f1 (the jaws stay 8 cm above)."""
    base, arm = spot.group_joints("base"), spot.group_joints("arm")
    spot.set_positions(base, spot_lp.model.places["p_f1"].base)
    grasp = (np.array([0.10, 0.0, 0.0]), np.array([0.0, 0.0, 0.0, 1.0]))
    spot.attach("e1", "arm", grasp)
    down = pose_from((0, 0, 0), (0.0, 1.5708, 0.0))[1]  # tip +x (and e1 +x) pointing down
    rng = np.random.default_rng(3)

    top = spot_lp.model.objects["f1"].surface.xyz[2]

    def reach(height: float) -> np.ndarray:
        e1 = (spot.pose_in("f1", (0.0, -0.15, top + height))[0], down)
        r = ik(spot, "arm", *compose(e1, invert(grasp)), 0.002, 0.05, rng,
               check_collisions=False)
        assert r.ok
        return r.q

    above, into = reach(0.08), reach(0.04)  # e1's lower end 2 cm above / 2 cm into the top
    assert spot.checker.is_valid(arm, above)
    want = compose(spot.link_pose("gripper_tip"), grasp)
    assert spot.object_pose("e1")[0] == pytest.approx(want[0], abs=1e-6)
    assert spot.object_pose("e1")[0][2] == pytest.approx(top + 0.08, abs=0.002)
    assert not spot.checker.is_valid(arm, into)
    contacts = spot.checker.contacts()
    assert [_fields(c)[:4] for c in contacts] == [("e1", "shape0", "f1", "shape0")]
    assert contacts[0].depth == pytest.approx(0.03, abs=0.003)  # 2 cm + f1's padding
    assert spot.checker.contacts(ignore=frozenset({"f1"})) == []
    with spot.checker.allowed([("e1", "f1")]):
        assert spot.checker.is_valid(arm, into)
    assert not spot.checker.is_valid(arm, into)
    spot.detach("e1")  # now e1 is world geometry stuck in f1: not the robot's business
    assert spot.checker.is_valid(arm, into)


def test_held_object_touching_the_robot_is_a_self_collision(spot: World) -> None:
    body = spot.link_pose("body")
    inside = compose(invert(spot.link_pose("gripper_tip")),
                     (body[0] + [-0.3, 0.0, 0.5], np.array([0, 0, 0, 1.0])))
    spot.attach("e1", "arm", inside)
    contacts = spot.checker.contacts()
    assert [c[:4] for c in map(_fields, contacts)] == [("spot", "body", "e1", "shape0")]
    assert contacts[0].depth == pytest.approx(0.12, abs=1e-6)  # 0.1 of torso + 0.02 of e1
    blame = spot.checker.blame(spot.group_joints("arm"), spot.get_positions(
        spot.group_joints("arm")))
    assert blame.self_collision and not blame.blamable


def test_is_valid_agrees_with_contacts(bimanual: World) -> None:
    joints = bimanual.group_joints("left") + bimanual.group_joints("right")
    lo, hi = bimanual.joint_limits(joints)
    rng = np.random.default_rng(5)
    verdicts = []
    for q in rng.uniform(lo, hi, size=(150, len(joints))):
        valid = bimanual.checker.is_valid(joints, q)
        assert valid == (bimanual.checker.contacts() == [])
        verdicts.append(valid)
    assert 0.1 < np.mean(verdicts) < 0.9  # both outcomes exercised


def test_blame_names_the_open_door(spot: World, spot_lp: LoadedProblem) -> None:
    base = spot.group_joints("base")
    at_board = spot_lp.model.places["p_b1"].base
    assert spot.checker.blame(base, at_board).free
    spot.set_model("d1", "open")
    snap = spot.snapshot()
    blame = spot.checker.blame(base, at_board)
    assert not blame.free and blame.blamable
    assert blame.blocking == ("d1",) and blame.sufficient == ("d1",)
    assert blame.clear_in == {"d1": ("closed",)} and blame.frees == {"d1": ("closed",)}
    assert blame.obstructions == ("d1",) and blame.fixed == ()
    assert {c.link_b for c in blame.contacts} == {"open.shape0"}
    assert spot.snapshot() == snap  # blame tried the closed model and put it back


def test_blame_separates_fixed_geometry(spot: World) -> None:
    base = spot.group_joints("base")
    spot.set_model("d1", "open")
    blame = spot.checker.blame(base, [0.3, -0.6, 0.0])  # across the dividing wall and door
    assert "wall_mid_south" in blame.fixed
    assert blame.blocking == ("d1",) and blame.sufficient == ()
    assert not blame.blamable
    assert spot.checker.blame(base, [0.3, -0.6, 0.0], candidates=[]).blocking == ()


def test_first_collision_on_a_segment(spot: World) -> None:
    base = spot.group_joints("base")
    assert spot.checker.first_collision(base, [-1.5, 2.0, 0.0], [-1.5, 0.5, 0.0]) is None
    hit = spot.checker.first_collision(base, [-1.5, 2.0, 0.0], [-1.5, 3.5, 0.0])
    assert hit is not None
    t, contacts = hit
    # the body's side (y + 0.25) meets the padded north wall (y = 3.0 - 0.01) at y = 2.74
    assert 2.0 + 1.5 * t == pytest.approx(2.74, abs=0.011)
    assert {c.body_b for c in contacts} == {"wall_north"}


def _reference_valid(w: World) -> bool:
    """A stateless check: closest points pair by pair, under the same ACM and roles."""
    from tasp_cli.world._pb import p

    cid, robot, held = w.client, w.robot, set(w.held_bodies())

    def keys(body: int) -> list[tuple[int, int]]:
        return [(body, k) for k in range(-1, p.getNumJoints(body, physicsClientId=cid))]

    mine = [(robot, k) for k in w.rb.geometric] + [k for b in held for k in keys(b)]
    world = [k for n in w.object_names() if w.body_of(n) not in held for k in keys(w.body_of(n))]
    for i, a in enumerate(mine):
        for b in mine[i + 1:] + world:
            if w.pairs.allowed(a, b) or (a[0] == b[0] != robot):
                continue
            pts = p.getClosestPoints(a[0], b[0], 0.0, a[1], b[1], physicsClientId=cid)
            if any(pt[8] < -1e-5 for pt in pts):
                return False
    return True


@pytest.mark.parametrize(("which", "groups", "hold"), [
    ("spot", ["base", "arm"], ("e1", "arm", "Pick")),
    ("bimanual", ["left", "right"], ("k0", "right", "Grasp"))])
def test_checker_agrees_with_a_stateless_reference(which: str, groups: list[str],
                                                   hold: tuple[str, str, str],
                                                   request: pytest.FixtureRequest) -> None:
    """Bullet keeps contact manifolds between calls; the verdicts must not depend on it."""
    w: World = request.getfixturevalue(which)
    g = w.problem.manifest.model.skills[hold[2]].grasps.poses[0]
    w.attach(hold[0], hold[1], invert(pose_from(g.xyz, g.rpy)))
    joints = [j for grp in groups for j in w.group_joints(grp)]
    lo, hi = w.joint_limits(joints)
    if "base" in groups:  # inside room A rather than across the whole URDF range
        lo[:2], hi[:2] = (-3.5, -0.8), (-0.8, 2.6)
    verdicts = []
    for q in np.random.default_rng(1).uniform(lo, hi, size=(100, len(joints))):
        valid = w.checker.is_valid(joints, q)
        assert valid == _reference_valid(w), q
        verdicts.append(valid)
    assert 0.1 < np.mean(verdicts) < 0.9
