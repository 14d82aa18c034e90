"""The ``learned_policy`` class's simulated skill through the simulated robot's own
context (skills/learned_policy.py ``close_door``): the shipped CloseDoor policy, run
closed loop by the whole-body servo, pushes the door the vendor routine opened back
shut. (tests/skills/test_close_door.py runs the policy on the door's own sim model.)
Real PyBullet (DIRECT) on the Spot problem's world, the robot posed by hand."""

from __future__ import annotations

import math
from collections.abc import Iterator

import pytest
from skill_bench import Bench, spot

from tasp_cli.skills.builtin import open_door
from tasp_cli.skills.learned_policy import CLOSED_TOL, close_door
from tasp_cli.skills.protocol import Status

OPEN = [{"kind": "model", "object": "d1", "from": "closed", "to": "open"}]
CLOSE = [{"kind": "model", "object": "d1", "from": "open", "to": "closed"}]


@pytest.fixture()
def bench() -> Iterator[Bench]:
    with spot() as b:
        b.base(-1.0, 0.0, 0.0)                            # open the door from room A
        b.reach(b.frame("d1", "handle"))
        assert open_door(b.context("OpenDoor", args={"door": "d1", "at": "p_d1_a"},
                                   changes=OPEN)).ok
        yield b


@pytest.mark.slow   # about 3 s: the door opened by the routine first, then closed
def test_the_policy_pushes_the_open_door_shut(bench: Bench) -> None:
    bench.arm([0.0, -3.1, 3.1, 0.0, 0.0, 0.0])           # stow, then walk round to room B
    bench.base(1.45, 0.25, math.pi)                      # p_d1_b
    bench.reach(bench.frame("d1", "handle", (0.0, 0.0, -math.pi / 2)))
    ctx = bench.context("CloseDoor", args={"door": "d1", "at": "p_d1_b"},
                        params=bench.skill_params("CloseDoor"), changes=CLOSE)
    out = close_door(ctx)
    assert out.status is Status.SUCCESS, out.message
    assert bench.sim.model_of("d1") == "closed"
    assert abs(out.data["final_joint"] - out.data["closed_value"]) < CLOSED_TOL
