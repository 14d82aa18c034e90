"""The ``force_control`` class's simulated skill on its own (skills/force_control.py):
the held eraser pressed on the board within its force band, swept until the board is
covered, ending where the termination envelope says; and without a surface to name, a
clear failure. Real PyBullet (DIRECT) on the Spot problem's world, the robot posed by
hand at the Erase skill's initiation."""

from __future__ import annotations

import math
from collections.abc import Iterator

import pytest
from skill_bench import Bench, hold, spot

from tasp_cli.skills.force_control import wipe
from tasp_cli.skills.protocol import Status
from tasp_cli.world.transforms import compose, pose_from

GRASP = pose_from([0.0, -0.005, 0.01], [0.0, 1.5708, 1.5708])     # Pick's top grasp
TOOL = ("e1", "face")
ARGS = {"board": "b1", "eraser": "e1", "at": "p_b1"}


@pytest.fixture()
def bench() -> Iterator[Bench]:
    with spot() as b:
        yield b


def _at_board(bench: Bench) -> tuple:
    """The robot at p_b1 holding the eraser, its felt at the Erase initiation; the
    termination pose (0.4 m along the board from there)."""
    bench.base(0.8, -0.53, -math.pi / 2)
    hold(bench, "e1", GRASP)
    start = compose(bench.sim.object_pose("b1"), pose_from([0.0, 0.2, 0.0], [0, 0, math.pi]))
    bench.reach(start, tool=TOOL)
    bench.felt(["b1"])
    return compose(start, pose_from([0.0, 0.4, 0.0]))


@pytest.mark.slow   # about 13 s of control steps over the whole board
def test_the_wipe_covers_the_board_within_its_force_band(bench: Bench) -> None:
    end = _at_board(bench)
    params = bench.skill_params("Erase")
    ctx = bench.context("Erase", args=ARGS, params=params, tool=TOOL, termination=end)
    out = wipe(ctx)
    assert out.status is Status.SUCCESS, out.message
    lo, hi = params["force_band"]
    assert out.data["coverage"] >= params["coverage"]
    assert lo <= out.data["mean_force"] <= hi
    assert out.data["in_band"] > 0.5
    assert bench.context("look").coverage("b1") == pytest.approx(out.data["coverage"],
                                                                 abs=1e-3)


def test_the_wipe_needs_a_tool_and_a_surface(bench: Bench) -> None:
    end = _at_board(bench)
    two = {"board": "b1", "other": "f1", "eraser": "e1"}   # two candidate surfaces
    out = wipe(bench.context("Erase", args=two, tool=TOOL, termination=end))
    assert out.status is Status.EXECUTION_FAILURE and "surface" in out.message
    assert wipe(bench.context("Erase", args=ARGS)).status is Status.EXECUTION_FAILURE
