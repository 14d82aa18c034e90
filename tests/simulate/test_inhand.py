"""The in-hand pose of a held tool is fused over the looks at it (simulate/inhand.py):
one look, taken while a knife hangs vertically, can put its blade a centimetre above the
bread once it is laid flat; the mean of the looks since the grasp does not."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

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


@pytest.mark.slow
@pytest.mark.parametrize("fused", [True, False])
def test_spread_reaches_the_bread_when_single_looks_at_the_knife_are_a_centimetre_off(
        bimanual_bundle: Path, monkeypatch: pytest.MonkeyPatch, fused: bool) -> None:
    """Every look at the held knife is 1.2 cm off in the world plane, alternately to
    either side (zero-mean noise, constructed). The knife hangs vertically after the
    scoop, so the look before Spread puts the blade too high or too low once it is laid
    flat: with one look the blade misses the bread; the mean of the looks finds it."""
    observe = executor_mod.observe
    looks: list[int] = []

    def alternating(sim: Any, pert: Any, rng: Any) -> Any:
        obs = observe(sim, pert, rng)
        if pert is executor_mod.EXACT:   # the mirror's view: the truth
            return obs
        for name, (group, local) in list(obs.held.items()):
            if sim.problem.model.objects[name].type != "knife":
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
    report = simulate(SimulateRequest(bimanual_bundle))
    spread = report.steps[-1]
    assert looks, "the knife was seen in the hand"
    if fused:
        assert report.success, report.summary()
        assert spread.data["coverage_b0"] >= 0.8
    else:   # the situation is the failure: one look is not enough
        assert not report.success
        assert spread.data.get("coverage_b0", 0.0) < 0.5, report.summary()
