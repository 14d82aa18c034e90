"""The ``trajectory_playback`` and ``builtin`` classes' simulated skills on their own:
playback pulls the drawer along its recorded path and switches the chest's model; the
vendor routine swings the door open by its handle (the door's joint moves by contact
only); a station routine marks only what rests on it, free of the hand. Real PyBullet
(DIRECT) on the Spot problem's world, the robot posed by hand."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest
from skill_bench import Bench, spot

from tasp_cli.skills.builtin import open_door, treat
from tasp_cli.skills.protocol import Status
from tasp_cli.skills.trajectory_playback import follow
from tasp_cli.world.transforms import pose_from


@pytest.fixture()
def bench() -> Iterator[Bench]:
    with spot() as b:
        yield b


def _at_drawer(bench: Bench) -> None:
    bench.base(-2.2, 0.0, math.pi)                        # p_c1, facing the chest
    bench.reach(bench.frame("c1", "handle", (0.0, 0.0, math.pi)))


def test_playback_pulls_the_drawer_along_the_recorded_path(bench: Bench) -> None:
    _at_drawer(bench)
    start = bench.sim.link_pose(bench.sim.tip_link("arm"))
    ctx = bench.context("OpenDrawer", args={"chest": "c1", "at": "p_c1"},
                        params=bench.skill_params("OpenDrawer"),
                        changes=[{"kind": "model", "object": "c1", "from": "closed",
                                  "to": "open"}])
    out = follow(ctx)
    assert out.status is Status.SUCCESS, out.message
    end = bench.sim.link_pose(bench.sim.tip_link("arm"))
    # -0.35 m along the initiation frame's x: the handle frame turned by pi, so +0.35
    # along the chest's x (the drawer pulls out along +x), the height kept
    np.testing.assert_allclose(end[0] - start[0], [0.35, 0.0, 0.0], atol=0.006)
    assert bench.sim.model_of("c1") == "open"


def test_playback_fails_at_a_waypoint_out_of_reach(bench: Bench) -> None:
    _at_drawer(bench)
    ctx = bench.context("OpenDrawer", args={"chest": "c1", "at": "p_c1"},
                        params={"path": [[0.0, 0.0, 0.0], [-2.5, 0.0, 0.0]]},
                        changes=[{"kind": "model", "object": "c1", "from": "closed",
                                  "to": "open"}])
    out = follow(ctx)
    assert out.status is Status.EXECUTION_FAILURE and "out of reach" in out.message
    assert bench.sim.model_of("c1") == "closed"          # nothing switched on a failure
    bad = bench.context("OpenDrawer", params={"path": [[0, 0, 0]], "frame": "world"})
    assert "unsupported trajectory frame" in follow(bad).message


DOOR = [{"kind": "model", "object": "d1", "from": "closed", "to": "open"}]


def test_the_vendor_routine_swings_the_door_open_by_its_handle(bench: Bench) -> None:
    bench.base(-1.0, 0.0, 0.0)                            # p_d1_a, facing the door
    bench.reach(bench.frame("d1", "handle"))
    out = open_door(bench.context("OpenDoor", args={"door": "d1", "at": "p_d1_a"},
                                  changes=DOOR))
    assert out.status is Status.SUCCESS, out.message
    assert out.data["door_angle"] == pytest.approx(-1.5708, abs=0.03)
    assert bench.sim.model_of("d1") == "open"


def test_the_vendor_routine_needs_the_hand_at_a_handle(bench: Bench) -> None:
    bench.base(-1.5, 2.0, 0.0)                            # p_start: nowhere near
    out = open_door(bench.context("OpenDoor", args={"door": "d1", "at": "p_start"},
                                  changes=DOOR))
    assert out.status is Status.EXECUTION_FAILURE and "handle" in out.message
    assert bench.sim.model_of("d1") == "closed"
    assert open_door(bench.context("OpenDoor")).status is Status.EXECUTION_FAILURE


TREAT = {"object": "obj", "station": "station", "mark": "clean", "duration": 0.3}


def test_a_station_routine_marks_what_rests_on_it(bench: Bench) -> None:
    bench.sim.set_object_pose("e1", pose_from([2.5, 2.7, 0.62]))
    bench.sim.settle(["e1"])
    ctx = bench.context("Clean", args={"obj": "e1", "station": "f1"}, params=TREAT)
    out = treat(ctx)
    assert out.status is Status.SUCCESS, out.message
    assert ctx.state["treated"] == {"clean": ["e1"]}
    # the eraser rests on the cabinet, not on the chest: no mark
    elsewhere = bench.context("Clean", args={"obj": "e1", "station": "c1"}, params=TREAT)
    out = treat(elsewhere)
    assert out.status is Status.EXECUTION_FAILURE and "does not rest on c1" in out.message
    assert ctx.state["treated"] == {"clean": ["e1"]}
    assert treat(bench.context("Clean", params={})).status is Status.EXECUTION_FAILURE
