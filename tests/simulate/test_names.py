"""Simulated skills read what they need from the manifest, never from names (issue 16).

`data/renamed/` is the Spot scenario with every name a skill could lean on changed:
the door's static models are `ajar`/`shut` (the chest's `out`/`in`), the door skills'
parameter is `portal`, the wipe's `panel` and `wiper`, the predicate `smudged`, the
frames `knob`. It must plan and simulate like the original.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest
from sim_helpers import plan

from tasp_cli.manifest.load import load_problem
from tasp_cli.simulate.run import simulate
from tasp_cli.simulate.settings import SimulateRequest
from tasp_cli.skills.builtin import open_door
from tasp_cli.skills.door_sim import DoorSpec
from tasp_cli.skills.protocol import model_change

RENAMED = Path(__file__).parent / "data" / "renamed" / "problem.yaml"


def test_door_spec_takes_the_models_the_change_names() -> None:
    lp = load_problem(RENAMED)
    spec = DoorSpec.from_problem(lp, "gate", closed="shut", open_="ajar", frame="knob")
    assert (spec.closed, spec.open) == (0.0, pytest.approx(-1.5708))
    assert spec.handle == pytest.approx((0.8, 0.06, 0.9))
    with pytest.raises(ValueError, match=r"no state 'open'.*states: shut, ajar"):
        DoorSpec.from_problem(lp, "gate", closed="shut", open_="open")


def test_a_door_skill_without_one_model_change_fails_with_the_reason() -> None:
    ctx = SimpleNamespace(skill="Unlatch", changes=[], params={}, args={"portal": "gate"})
    with pytest.raises(ValueError, match="exactly one static-model change"):
        model_change(ctx, "Unlatch")   # type: ignore[arg-type]
    out = open_door(ctx)   # type: ignore[arg-type]
    assert not out.ok and "Unlatch needs exactly one static-model change" in out.message
    ch = {"kind": "model", "object": "gate", "from": "shut", "to": "ajar"}
    assert model_change(SimpleNamespace(changes=[ch]), "U") is ch   # type: ignore[arg-type]


@pytest.mark.slow
def test_renamed_models_and_parameters_plan_and_simulate(tmp_path: Path) -> None:
    bundle = plan(RENAMED, tmp_path / "b")
    report = simulate(SimulateRequest(bundle))
    assert report.success, report.summary()
    assert report.goal == {"not smudged(slate1)": True}
    by_skill = {s.skill: s for s in report.steps}
    assert by_skill["Unlatch"].data["door_angle"] == pytest.approx(-1.5708, abs=0.05)
    assert abs(by_skill["Latch"].data["final_joint"]) < 0.05
    assert by_skill["Wipe"].data["coverage"] >= 0.9
