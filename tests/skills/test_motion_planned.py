"""The ``motion_planned`` class's simulated skills on their own (skills/motion_planned.py):
navigation drives the base along its path and stops at what it hits; a pick holds only
what is between the fingers; a place lets go and checks where the object came to rest.
Real PyBullet (DIRECT) on the Spot problem's world, the robot posed by hand."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest
from skill_bench import BASE, Bench, spot

from tasp_cli.skills.motion_planned import navigate, pick, place
from tasp_cli.skills.protocol import Status
from tasp_cli.world.transforms import compose, pose_from


@pytest.fixture()
def bench() -> Iterator[Bench]:
    with spot() as b:
        yield b


def _line(a: list[float], b: list[float], n: int = 20) -> np.ndarray:
    return np.linspace(a, b, n)


def test_navigate_follows_its_path_to_the_end(bench: Bench) -> None:
    path = np.vstack([_line([-1.5, 2.0, 0.0], [-1.0, 1.0, 0.0]),
                      _line([-1.0, 1.0, 0.0], [-1.0, 0.0, -0.5])])
    out = navigate(bench.context("GoTo", group=None, segment=(BASE, path)))
    assert out.status is Status.SUCCESS, out.message
    np.testing.assert_allclose(bench.sim.get_positions(BASE), path[-1], atol=1e-6)


def test_navigate_stops_at_a_wall_and_names_it(bench: Bench) -> None:
    path = _line([-1.0, 1.5, 0.0], [1.0, 1.5, 0.0], 60)        # through wall_mid_north
    out = navigate(bench.context("GoTo", group=None, segment=(BASE, path)))
    assert out.status is Status.EXECUTION_FAILURE
    assert "wall_mid_north" in out.message
    assert bench.sim.get_positions(BASE)[0] < 0.0               # still in room A
    assert navigate(bench.context("GoTo", group=None)).status is Status.EXECUTION_FAILURE


def _eraser_on_cabinet(bench: Bench, dx: float = 0.0) -> None:
    """The eraser on the cabinet f1's top, the robot at p_f1 facing it, the hand open
    at the skill's top grasp (moved ``dx`` along the cabinet afterwards)."""
    bench.sim.set_object_pose("e1", pose_from([2.5, 2.62, 0.62], [0.0, 0.0, 0.0]))
    bench.base(2.5, 1.85, math.pi / 2)
    bench.context("Pick").gripper("arm", close=False)
    grasp = pose_from([0.0, -0.005, 0.01], [0.0, 1.5708, 1.5708])
    bench.reach(compose(bench.sim.object_pose("e1"), grasp))
    if dx:
        bench.sim.set_object_pose("e1", pose_from([2.5 + dx, 2.62, 0.62], [0.0, 0.0, 0.0]))
    bench.sim.settle(["e1"])


ATTACH = [{"kind": "attach", "object": "e1", "group": "arm"}]
ARGS = {"obj": "e1", "src": "f1", "at": "p_f1"}


def test_pick_holds_what_is_between_the_fingers_and_place_sets_it_down(bench: Bench) -> None:
    _eraser_on_cabinet(bench)
    out = pick(bench.context("Pick", args=ARGS, changes=ATTACH))
    assert out.status is Status.SUCCESS, out.message
    assert out.data["contacts"] >= 2 and "e1" in bench.sim.holds
    detach = [{"kind": "detach", "object": "e1", "onto": "f1"}]
    out = place(bench.context("Place", args={"obj": "e1", "dst": "f1", "at": "p_f1"},
                              changes=detach))
    assert out.status is Status.SUCCESS, out.message
    assert "e1" not in bench.sim.holds and out.data["tilt"] < 0.35
    assert bench.sim.contact_points("e1", "f1", 0.003)


def test_pick_fails_when_the_object_is_not_between_the_fingers(bench: Bench) -> None:
    _eraser_on_cabinet(bench, dx=0.2)
    out = pick(bench.context("Pick", args=ARGS, changes=ATTACH))
    assert out.status is Status.EXECUTION_FAILURE
    assert "not between the fingers" in out.message and "e1" not in bench.sim.holds
    assert pick(bench.context("Pick", args=ARGS)).status is Status.EXECUTION_FAILURE


def test_place_fails_when_the_object_rests_elsewhere(bench: Bench) -> None:
    _eraser_on_cabinet(bench)
    assert pick(bench.context("Pick", args=ARGS, changes=ATTACH)).ok
    detach = [{"kind": "detach", "object": "e1", "onto": "c1"}]    # not where it is
    out = place(bench.context("Place", args={"obj": "e1", "dst": "c1", "at": "p_f1"},
                              changes=detach))
    assert out.status is Status.EXECUTION_FAILURE and "not on c1" in out.message
