"""A sim-model joint pressed past a limit rests at that limit (world/physics.py).

Bullet's joint limit is a soft constraint: a door the robot pressed 0.04 rad past its
closed stop was thrown back fully open once let go, which made the Spot scenario's
navigation to the board (after CloseDoor) fail. Both the Spot door (closed at its
upper limit) and a door of this test's own that swings the other way (closed at its
lower limit) must stay shut; a door between its stops must be left where it is."""

from __future__ import annotations

from pathlib import Path

import pytest

from tasp_cli.manifest.load import LoadedProblem, load_problem
from tasp_cli.world._pb import p
from tasp_cli.world.physics import HZ, PhysicsWorld

SWING = Path(__file__).parent / "data" / "swing_door.yaml"


def _after(w: PhysicsWorld, door: str, start: float, seconds: float = 2.0) -> tuple[float, float]:
    o = w.objects[door]
    p.resetJointState(o.body, o.joint, start, 0.0, physicsClientId=w.client)
    w.step(round(seconds * HZ))
    return w.joint_state(door)


@pytest.mark.parametrize("past", [0.01, 0.04, 0.06])
def test_spot_door_pressed_past_its_closed_stop_stays_shut(spot_lp: LoadedProblem,
                                                           past: float) -> None:
    with PhysicsWorld(spot_lp) as w:
        q, rate = _after(w, "d1", 0.0 + past)
    assert q == pytest.approx(0.0, abs=1e-6) and abs(rate) < 1e-6


@pytest.mark.parametrize(("start", "stop"), [(-0.04, 0.0), (1.64, 1.6)])
def test_a_door_closed_at_its_lower_limit_stops_at_either_end(start: float,
                                                              stop: float) -> None:
    with PhysicsWorld(load_problem(SWING)) as w:
        assert w.stops and w.stops[0][2:] == (0.0, 1.6)
        q, rate = _after(w, "d2", start)
    assert q == pytest.approx(stop, abs=1e-6) and abs(rate) < 1e-6


def test_a_door_between_its_stops_is_left_alone(spot_lp: LoadedProblem) -> None:
    with PhysicsWorld(spot_lp) as w:
        q, _ = _after(w, "d1", -0.03)
    assert q == pytest.approx(-0.03, abs=2e-3)    # friction holds it, nothing resets it
