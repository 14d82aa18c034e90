"""Execution recovers from what the plan could not know (issue 16): an object pushed
on the way in is looked at again and re-grasped; a wipe whose tool is not where the
robot believes finds the surface along its normal and re-acquires contact."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from sim_helpers import PROBLEMS, plan

from tasp_cli.simulate import executor as executor_mod
from tasp_cli.simulate.executor import SimExecutor
from tasp_cli.simulate.run import simulate
from tasp_cli.simulate.settings import SimulateRequest
from tasp_cli.world.transforms import as_pose, compose


@pytest.fixture(scope="module")
def kuka_bundle(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return plan(PROBLEMS / "bench" / "kuka_cook.yaml", tmp_path_factory.mktemp("kuka") / "b")


@pytest.mark.parametrize("push", [(0.06, 0.0), (0.0, -0.06)])
def test_an_object_pushed_before_the_grasp_is_seen_again_and_regrasped(
        kuka_bundle: Path, monkeypatch: pytest.MonkeyPatch, push: tuple[float, float]) -> None:
    """The first grasp's object is moved 6 cm in the physics after the head was planned
    and followed (as a push on the way in would): the jaws close beside it, the runner
    backs out, observes, re-plans the head and grasps it where it is."""
    run_skill = SimExecutor.run_skill
    pushed: list[str] = []

    def pushing(self: SimExecutor, call: Any) -> Any:
        attach = [c["object"] for c in call.changes if c["kind"] == "attach"]
        if attach and not pushed:
            pushed.append(attach[0])
            sim = self.run.sim
            pos, quat = sim.object_pose(attach[0])
            sim._place(sim.objects[attach[0]], (pos + np.array([*push, 0.0]), quat))
        return run_skill(self, call)

    monkeypatch.setattr(SimExecutor, "run_skill", pushing)
    report = simulate(SimulateRequest(kuka_bundle))
    assert pushed, "the bundle has a grasping step"
    assert report.success, report.summary()
    first = report.steps[0]
    assert "regrasp" in first.replanned
    assert first.reason == f"{pushed[0]} grasped"


@pytest.mark.slow
def test_a_wipe_whose_tool_is_off_searches_for_the_surface(
        spot_bundle: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The robot perceives the held eraser 2.5 cm further along its felt's normal than
    it is (beyond what the force loop's depth range makes up): the wipe presses, finds no
    force, shifts along the surface normal until the force is in its band, and covers
    the board."""
    observe = executor_mod.observe

    def off(sim: Any, pert: Any, rng: Any) -> Any:
        obs = observe(sim, pert, rng)
        if pert is executor_mod.EXACT:   # the mirror's view: the truth
            return obs
        for name, (group, local) in list(obs.held.items()):
            if name == "e1":   # the scenario's eraser; its felt's +x is the object's -z
                obs.held[name] = (group, compose(local, as_pose((0.0, 0.0, -0.025))))
        return obs

    monkeypatch.setattr(executor_mod, "observe", off)
    report = simulate(SimulateRequest(spot_bundle))
    assert report.success, report.summary()
    erase = report.steps[-1]
    assert erase.data["depth_bias"] >= 0.01   # the search went 1 cm or more further in
    assert erase.data["coverage"] >= 0.9


@pytest.mark.slow
def test_a_press_beyond_the_arms_reach_leaves_the_point_instead_of_searching_deeper(
        spot_bundle: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The wipe's first point is reachable at the board's face but not into it (as at
    the edge of the arm's reach): the press must leave that point as missed, not read
    the missing force as a surface further away, deepen its search to the limit and
    drive the hand on into the wall behind the board (what it did under 3 cm of noise:
    'wiping collides with wall_south', coverage 0)."""
    from tasp_cli.skills import force_control

    ik, press = force_control._Wiper.ik, force_control._Wiper.press
    first: list[tuple[float, float]] = []     # where the wipe first presses

    def first_press(self: Any, pt: Any, seed: Any) -> Any:
        if not first:
            first.append(pt)
        return press(self, pt, seed)

    def short_reach(self: Any, pt: Any, depth: float, seed: Any, tol: float = 0.002
                    ) -> Any:
        if first and pt == first[0] and depth > 0.0:
            return None
        return ik(self, pt, depth, seed, tol)

    monkeypatch.setattr(force_control._Wiper, "press", first_press)
    monkeypatch.setattr(force_control._Wiper, "ik", short_reach)
    report = simulate(SimulateRequest(spot_bundle))
    erase = report.steps[-1]
    assert report.success, report.summary()
    assert erase.data["depth_bias"] == 0.0     # no search: the surface was where believed
    assert erase.data["missed"] >= 1           # the press out of reach was left out
    assert erase.data["coverage"] >= 0.9


def test_the_base_poses_a_runner_may_step_to_are_nearest_first_and_along_its_axes() -> None:
    """After a navigation the runner keeps where else the base could stand for the next
    step (used when no head reaches from where it stopped): the goal carried by
    translation only and the other goals first, then 5 and 10 cm steps along the base's
    own x and y (forward first), never the pose it already stands at."""
    from tasp_cli.simulate.recovery import stand_alternatives

    moved = np.array([1.0, 2.0, math.pi / 2])        # carried with a turned reference
    planned = np.array([0.9, 2.1, math.pi / 2 - 0.2])
    out = stand_alternatives([moved, planned])
    np.testing.assert_allclose(out[0], [1.0, 2.0, math.pi / 2 - 0.2])   # translation only
    np.testing.assert_allclose(out[1], planned)
    steps = out[2:]
    assert len(steps) == 8
    np.testing.assert_allclose(steps[0], [1.0, 2.05, math.pi / 2], atol=1e-12)  # forward
    assert all(s[2] == moved[2] for s in steps)
    assert [round(float(np.hypot(*(s[:2] - moved[:2]))), 3) for s in steps] == \
        [0.05] * 4 + [0.1] * 4
    only = stand_alternatives([moved])                 # one goal: only the steps
    assert len(only) == 8


@pytest.mark.slow
def test_a_lift_off_the_surface_goes_on_where_the_arm_holds_its_line_only_roughly(
        spot_bundle: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every arm configuration more than 1 cm off the board is a few millimetres off the
    lift's line (as with a wrist pinned at its limit, seen under 3 cm of noise): held to
    the 2 mm of a press, every lift stopped short and every stroke after the first was
    left out ('the arm cannot back off the surface'); off the surface the lift follows
    its line to AIR_TOL and the wipe covers the board."""
    from tasp_cli.skills import force_control

    ik = force_control._Wiper.ik

    def pinned(self: Any, pt: Any, depth: float, seed: Any, tol: float = 0.002) -> Any:
        if depth + self.loop.bias < -0.01 and tol < 0.005:
            return None
        return ik(self, pt, depth, seed, tol)

    monkeypatch.setattr(force_control._Wiper, "ik", pinned)
    report = simulate(SimulateRequest(spot_bundle))
    erase = report.steps[-1]
    assert report.success, report.summary()
    assert erase.data["skipped"] == 0
    assert erase.data["coverage"] >= 0.9


def test_a_head_whose_pre_pose_has_no_ik_backs_the_line_out_of_the_target(
        kuka_bundle: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every re-resolved pre-pose has no IK solution near the planned branch (as after a
    support turned under the object): each re-planned head traces its straight approach
    backwards from the configuration at the target and follows it reversed."""
    from tasp_cli.simulate.adjust import Adjuster
    from tasp_cli.simulate.settings import Perturbation

    ik = Adjuster._ik
    refused: list[tuple[Any, ...]] = []

    def no_pre_pose(self: Adjuster, goal: Any, pose: Any, seed_q: Any, key: tuple[Any, ...],
                    named: frozenset[str], allow: bool) -> Any:
        if "pre" in key:
            refused.append(key)
            return None
        return ik(self, goal, pose, seed_q, key, named, allow)

    monkeypatch.setattr(Adjuster, "_ik", no_pre_pose)
    report = simulate(SimulateRequest(kuka_bundle, seed=1,
                                      perturbation=Perturbation.from_sigma(0.01)))
    assert refused, "some head was re-planned with a straight approach"
    assert report.success, report.summary()
    assert any("head" in s.replanned for s in report.steps)


def test_a_placement_brought_inside_a_fixed_arms_reach_is_moved_out_on_its_support(
        kuka_bundle: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The sink stands 9 cm nearer the fixed arm than the map says (as the floor's and its
    own displacement put it under 3 cm of noise): the planned placement is then closer
    to the arm's base than it can reach from above, and so are the 1.5 and 3 cm shifts;
    a placement 5-8 cm further out on the sink is reached and the celery rests there."""
    from tasp_cli.simulate import observation

    def nearer(world: Any, pert: Any, rng: Any) -> dict[str, list[float]]:
        pos, quat = world.object_pose("sink")
        world.set_object_pose("sink", (pos + np.array([0.09, 0.0, 0.0]), quat))
        return {"sink": [0.09, 0.0, 0.0]}

    monkeypatch.setattr(observation, "displace", nearer)
    report = simulate(SimulateRequest(kuka_bundle))
    assert report.displaced == {"sink": [0.09, 0.0, 0.0]}
    assert report.success, report.summary()
    place = report.steps[1]
    assert place.skill == "Place" and "head" in place.replanned
