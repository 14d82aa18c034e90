"""A trajectory playback planned whole before the tool moves (skills/playback_plan.py),
in the two situations waypoint-by-waypoint IK could not get out of once under way.
Real PyBullet (DIRECT) on the bimanual problem's world, the arms posed by hand:

- the opener's elbow (left_j4) 0.1 rad from its limit, where Open's 8 cm lift with
  its half turn needs 0.105: on a 7-DoF arm with spherical shoulder and wrist the
  elbow angle is set by the tool position, so no configuration at the same start
  helps, and the lift passes the limit at waypoint 61 from there; a start moved under
  8 mm inside the initiation envelope follows it whole;
- Scoop's dip, whose knife hand's forearm meets the forearm of the arm holding the jar
  at the bottom of the dip (the arms, jar and knife as a run had them): a start turned
  inside the initiation envelope dips clear of it;
- our own problem of the first class on another robot (iiwa_pump's press).
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest
from skill_bench import ROOT, Bench, bimanual

from tasp_cli.manifest.load import load_problem
from tasp_cli.skills.protocol import Status
from tasp_cli.skills.trajectory_playback import follow
from tasp_cli.world.transforms import angle_between, as_pose, compose, pose_from

#: The opener folded with its elbow 0.097 rad from its limit (-2.094 rad).
FOLDED = [-0.465, 0.967, -0.001, -1.997, -1.114, -0.129, -2.478]
J4_LIMIT = -2.0944


@pytest.fixture()
def bench() -> Iterator[Bench]:
    with bimanual() as b:
        yield b


def _open_ctx(bench: Bench, envelope: bool):
    bench.arm([0.0] * 7, "right")                  # the other arm straight up, out of the way
    bench.arm(FOLDED, "left")
    start = bench.sim.link_pose(bench.sim.tip_link("left"))
    ctx = bench.context("Open", group="left", params=bench.skill_params("Open"),
                        initiation=(start, 0.01, 0.1) if envelope else None,
                        termination=compose(start, as_pose([0.0, 0.0, -0.08])),
                        termination_tol=(0.02, 0.2))
    return ctx, start


def test_a_lift_past_the_elbow_limit_starts_elsewhere_inside_the_envelope(bench: Bench
                                                                         ) -> None:
    ctx, start = _open_ctx(bench, envelope=True)
    out = follow(ctx)
    assert out.status is Status.SUCCESS, out.message
    assert 0.0 < out.data["start_moved_m"] <= 0.8 * 0.01 + 1e-6    # inside the envelope
    end = bench.sim.link_pose(bench.sim.tip_link("left"))
    # the termination envelope: 8 cm up the initiation frame's -z (the tip points down),
    # turned back as it started, within the Open's 2 cm / 0.2 rad
    want = compose(start, as_pose([0.0, 0.0, -0.08]))
    assert float(np.linalg.norm(end[0] - want[0])) <= 0.02
    assert angle_between(end[1], want[1]) <= 0.2
    q = bench.sim.get_positions(bench.sim.group_joints("left"))
    assert q[3] >= J4_LIMIT - 1e-6


def test_without_an_envelope_the_lift_fails_where_the_elbow_stops(bench: Bench) -> None:
    ctx, start = _open_ctx(bench, envelope=False)
    out = follow(ctx)
    assert out.status is Status.EXECUTION_FAILURE
    assert "waypoint 61 of the trajectory is out of reach" in out.message, out.message
    # planned before moving: the arm has not left its start
    now = bench.sim.link_pose(bench.sim.tip_link("left"))
    assert float(np.linalg.norm(now[0] - start[0])) < 1e-6


#: Both arms, the jar (held by the right hand, lid off) and the knife (held by the left
#: by its handle) where a run had them at Scoop's initiation: the grasps are the objects'
#: poses in the tip frames.
ARMS = {"left": [-0.78531, 1.29982, -0.04894, -1.42090, 0.97842, 1.90859, 0.06821],
        "right": [-0.89322, 2.00717, 0.62565, -1.63302, 1.41898, 1.08204, -0.56410]}
GRASPS = {"j0": ("right", ([-0.070028, -0.000961, -0.000714],
                           [-0.638080, -0.305025, -0.637562, -0.305498])),
          "k0": ("left", ([-0.045914, -0.003541, 0.011776],
                          [-0.000179, -0.999999, 0.000431, -0.000157]))}


def _scoop_ctx(bench: Bench, envelope: bool):
    for group, q in ARMS.items():
        bench.arm(q, group)
    hold = bench.context("hold")
    for name, (group, grasp) in GRASPS.items():
        tip = bench.sim.link_pose(bench.sim.tip_link(group))
        if name == "j0":
            for w in (bench.sim, bench.mirror, bench.belief):
                w.set_model(name, "open")
        bench.sim.set_object_pose(name, compose(tip, as_pose(*grasp)))
        hold.attach(name, group)
    tool = ("k0", "blade")
    start = hold.tool_pose("left", tool)
    ctx = bench.context("Scoop", group="left", tool=tool, params=bench.skill_params("Scoop"),
                        args={"knife": "k0", "jar": "j0", "hand": "left"},
                        initiation=(start, 0.01, 0.15) if envelope else None,
                        termination=compose(start, as_pose([-0.1, 0.0, 0.0])),
                        termination_tol=(0.02, 0.2))
    return ctx, start


def test_a_dip_meeting_the_other_arm_starts_turned_inside_the_envelope(bench: Bench
                                                                      ) -> None:
    ctx, _ = _scoop_ctx(bench, envelope=True)
    out = follow(ctx)
    assert out.status is Status.SUCCESS, out.message
    assert out.data["lead_in"] > 0
    assert out.data["start_moved_m"] <= 0.8 * 0.01 + 1e-6


def test_without_an_envelope_the_dip_stops_before_it_moves(bench: Bench) -> None:
    """No other configuration at the same start dips clear (the swivels are tried), and
    nothing moved: the failure is found before the arm is under way."""
    ctx, _ = _scoop_ctx(bench, envelope=False)
    q0 = bench.sim.get_positions(bench.sim.group_joints("left"))
    out = follow(ctx)
    assert out.status is Status.EXECUTION_FAILURE
    assert "collides with itself at waypoint" in out.message, out.message
    assert "other starts tried" in out.message
    np.testing.assert_allclose(bench.sim.get_positions(bench.sim.group_joints("left")), q0)


def test_our_own_press_past_the_elbow_limit_starts_elsewhere_inside_the_envelope() -> None:
    """iiwa_pump (problems/bench): the dispenser 2 cm nearer the arm's base than the
    problem has it, so the 5 cm press folds the elbow past its limit from the start the
    hand reached; from a start inside the initiation envelope it presses whole."""
    lp = load_problem(ROOT / "problems" / "bench" / "iiwa_pump.yaml")
    with Bench(lp) as bench:
        bench.sim.set_object_pose("d1", pose_from([0.28, 0.0, 0.35]))
        goal = bench.frame("d1", "pump", (math.pi, 0.0, 0.0))
        bench.reach(goal)
        args, params = {"d": "d1"}, bench.skill_params("Press")
        change = [{"kind": "model", "object": "d1", "from": "ready", "to": "pumped"}]
        alone = follow(bench.context("Press", args=args, params=params, changes=change))
        assert alone.status is Status.EXECUTION_FAILURE and "out of reach" in alone.message
        assert bench.sim.model_of("d1") == "ready"
        out = follow(bench.context("Press", args=args, params=params, changes=change,
                                   initiation=(goal, 0.01, 0.1), termination=goal,
                                   termination_tol=(0.02, 0.2)))
        assert out.status is Status.SUCCESS, out.message
        assert out.data["lead_in"] > 0 and out.data["start_moved_m"] <= 0.008 + 1e-6
        assert bench.sim.model_of("d1") == "pumped"
