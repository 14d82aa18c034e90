"""The ``force_control`` class's simulated skill on its own (skills/force_control.py):
the held eraser pressed on the board within its force band, swept until the board is
covered, ending where the termination envelope says (off the face when a tilted start
puts the end there); and without a surface to name, a
clear failure. Real PyBullet (DIRECT) on the Spot problem's world, the robot posed by
hand at the Erase skill's initiation."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest
from skill_bench import Bench, hold, spot

from tasp_cli.skills.force_control import wipe
from tasp_cli.skills.protocol import Status
from tasp_cli.world.transforms import compose, invert, pose_from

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


@pytest.mark.slow   # 8-12 s: a stroke, then the end
@pytest.mark.parametrize("turn", [0.06, -0.06])
def test_the_tool_ends_off_the_face_where_a_tilted_start_puts_the_end(bench: Bench,
                                                                      turn: float) -> None:
    """The termination is given from where the tool started: a start turned 0.06 rad
    against the board puts the end 40 cm along it 2.4 cm in front of the face (or behind
    it), where the envelope's 2 cm does not reach from the face. In front, the tool
    lifts off to end there; behind, it stays on the face, as far as it can get."""
    bench.base(0.8, -0.53, -math.pi / 2)
    hold(bench, "e1", GRASP)
    board = bench.sim.object_pose("b1")
    start = compose(board, pose_from([0.0, 0.2, 0.0], [0, 0, math.pi + turn]))
    bench.reach(start, tool=TOOL)
    bench.felt(["b1"])
    end = compose(start, pose_from([0.0, 0.4, 0.0]))
    off = float(compose(invert(board), end)[0][0])        # in front of the face: > 0
    assert 0.02 < abs(off) < 0.03
    params = {**bench.skill_params("Erase"), "coverage": 0.05}     # one stroke, then end
    ctx = bench.context("Erase", args=ARGS, params=params, tool=TOOL, termination=end)
    out = wipe(ctx)
    assert out.status is Status.SUCCESS, out.message
    now = bench.context("look").tool_pose("arm", TOOL)
    err = float(np.linalg.norm(now[0] - end[0]))
    if off > 0:
        assert err <= 0.01, f"{err:.4f} m from the end"
    else:
        assert err == pytest.approx(abs(off), abs=0.01)
