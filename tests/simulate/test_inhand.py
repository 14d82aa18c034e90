"""The in-hand pose of a held tool is fused over the looks at it (simulate/inhand.py):
one look, taken while a knife hangs vertically, can put its blade a centimetre above the
bread once it is laid flat; the mean of the looks since the grasp does not."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from sim_helpers import PROBLEMS, plan

from tasp_cli.simulate import executor as executor_mod
from tasp_cli.simulate.inhand import SLIPPED, HeldEstimates
from tasp_cli.simulate.observation import Observation
from tasp_cli.simulate.run import simulate
from tasp_cli.simulate.settings import SimulateRequest
from tasp_cli.world.transforms import angle_between, compose, invert, yaw_quat

ID = np.array([0.0, 0.0, 0.0, 1.0])


def _obs(held: dict[str, tuple[str, Any]]) -> Observation:
    return Observation({}, {}, {}, dict(held))


def test_looks_at_a_held_object_are_averaged_until_it_is_let_go() -> None:
    est = HeldEstimates()
    looks = [np.array([0.01, 0.0, 0.0]), np.array([-0.01, 0.0, 0.0]),
             np.array([0.004, 0.002, 0.0])]
    for k, pos in enumerate(looks, start=1):
        out = est.fuse(_obs({"k": ("left", (pos, yaw_quat(0.02 * (-1) ** k)))}))
        assert est.looks("k") == k
    fused = out.held["k"][1]
    np.testing.assert_allclose(fused[0], np.mean(looks, axis=0), atol=1e-12)
    assert angle_between(fused[1], yaw_quat(-0.02 / 3)) < 1e-6
    est.fuse(_obs({}))                                   # let go: forgotten
    assert est.looks("k") == 0
    again = est.fuse(_obs({"k": ("left", (looks[0], ID))}))
    np.testing.assert_allclose(again.held["k"][1][0], looks[0])


def test_a_look_far_from_the_estimate_or_in_the_other_hand_starts_it_again() -> None:
    est = HeldEstimates()
    est.fuse(_obs({"k": ("left", (np.zeros(3), ID))}))
    est.fuse(_obs({"k": ("left", (np.zeros(3), ID))}))
    slipped = np.array([SLIPPED[0] + 0.01, 0.0, 0.0])
    out = est.fuse(_obs({"k": ("left", (slipped, ID))}))   # moved in the hand
    assert est.looks("k") == 1
    np.testing.assert_allclose(out.held["k"][1][0], slipped)
    est.fuse(_obs({"k": ("right", (slipped, ID))}))        # handed over
    assert est.looks("k") == 1


@pytest.fixture(scope="module")
def paint_bundle(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return plan(PROBLEMS / "bench" / "iiwa_paint.yaml", tmp_path_factory.mktemp("paint") / "b")


#: The shipped bimanual scenario's knife and our own iiwa_paint's brush, the tools whose
#: playback skill works with their frame; and the surface each last step covers.
SCENARIOS = {"bimanual": ("knife", "coverage_b0"), "paint": ("brush", "coverage_t1")}


@pytest.mark.slow
@pytest.mark.parametrize("fused", [True, False])
@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
def test_a_tool_laid_flat_reaches_its_surface_when_single_looks_are_a_centimetre_off(
        request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch, scenario: str,
        fused: bool) -> None:
    """Every look at the held tool is 1.2 cm off in the world plane, alternately to
    either side (zero-mean noise, constructed). The tool hangs vertically after the
    dip, so the look before the stroke puts its working face too high or too low once
    it is laid flat: with one look it misses the surface; the mean of the looks finds
    it."""
    bundle = request.getfixturevalue(f"{scenario}_bundle")
    kind, covered = SCENARIOS[scenario]
    observe = executor_mod.observe
    looks: list[int] = []

    def alternating(sim: Any, pert: Any, rng: Any) -> Any:
        obs = observe(sim, pert, rng)
        if pert is executor_mod.EXACT:   # the mirror's view: the truth
            return obs
        for name, (group, local) in list(obs.held.items()):
            if sim.problem.model.objects[name].type != kind:
                continue
            looks.append(1)
            tip = sim.link_frame(sim.holds[name].tip)
            seen = compose(tip, local)
            side = 0.012 if len(looks) % 2 else -0.012
            seen = (seen[0] + np.array([0.0, side, 0.0]), seen[1])
            obs.held[name] = (group, compose(invert(tip), seen))
        return obs

    monkeypatch.setattr(executor_mod, "observe", alternating)
    if not fused:
        monkeypatch.setattr(HeldEstimates, "fuse", lambda self, obs: obs)
    report = simulate(SimulateRequest(bundle))
    spread = report.steps[-1]
    assert looks, "the knife was seen in the hand"
    if fused:
        assert report.success, report.summary()
        assert spread.data[covered] >= 0.8
    else:   # the situation is the failure: one look is not enough
        assert not report.success
        assert spread.data.get(covered, 0.0) < 0.5, report.summary()


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_our_own_painting_scenario_simulates_under_three_centimetres(
        paint_bundle: Path, seed: int) -> None:
    """iiwa_paint (a single iiwa, a brush dipped bristles-down, then laid flat on a tile:
    the Spread class on another robot and bench) under 3 cm of displacement and its
    observation noise; the 20-seed rate is benchmarks/simulate.py's."""
    from tasp_cli.simulate.settings import Perturbation

    report = simulate(SimulateRequest(paint_bundle, seed=seed,
                                      perturbation=Perturbation.from_sigma(0.03)))
    assert report.success, report.summary()
    assert report.steps[-1].data["coverage_t1"] >= 0.5
