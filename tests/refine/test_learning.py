"""Learning from failures end to end (real Fast Downward, OMPL and PyBullet): failure
facts that make the task planner swap hands, support facts that keep a movable
obstructer from being set straight back where it blocks, facts in plan.json."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from refine_helpers import PROBLEMS, plan

from tasp_cli.refine.run import PlanReport

pytestmark = pytest.mark.slow

LEARN = PROBLEMS / "learn"


def steps(report: PlanReport) -> list[tuple[str, tuple[str, ...]]]:
    return [(s["skill"], tuple(s["args"])) for s in report.summary["plan"]]


@pytest.mark.parametrize("seed", [0, 1])
def test_the_default_hand_assignment_is_infeasible_so_the_hands_swap(
        tmp_path: Path, seed: int) -> None:
    report = plan(LEARN / "bimanual_swap_hands.yaml", tmp_path / "out", seed=seed)
    p = steps(report)
    assert p[0] == ("Grasp", ("honey_pot", "left"))
    assert p[-1] == ("Spread", ("spreader", "cracker", "right"))
    facts = report.summary["facts"]
    learned = [f for f in facts if f["kind"] == "infeasible"]
    assert learned, facts
    for f in learned:      # each rules out a step of a plan that held the pot on the right
        prov = f["provenance"]
        assert "Grasp(honey_pot, right)" in prov["plan"]
        # the summary counts steps from 1 (found_at_step), as messages do
        assert prov["plan"][f["found_at_step"] - 1] == f"{f['skill']}({', '.join(f['args'])})"
        assert f["budget"] == prov["samples_per_step"] == 6 and prov["reason"]
        assert all(c[0] in ("attached", "unmoved") for c in f["conditions"])
    stats = report.summary["statistics"]
    assert stats["failure_facts"] == len(learned) and stats["task_plans"] == 1 + len(learned)
    on_disk = json.loads((report.bundle / "plan.json").read_text())["facts"]
    assert [(f["skill"], f["args"]) for f in on_disk] == [
        (f["skill"], f["args"]) for f in facts]


def test_a_guard_on_its_goal_strip_goes_elsewhere_and_comes_back(tmp_path: Path) -> None:
    report = plan(LEARN / "return_the_guard.yaml", tmp_path / "out")
    p = steps(report)
    assert p == [("Pick", ("guard", "ledge")), ("Place", ("guard", "stand")),
                 ("Pick", ("prize", "ledge")), ("Place", ("prize", "stand")),
                 ("Pick", ("guard", "stand")), ("Place", ("guard", "ledge"))]
    facts = [(f["obstructer"], f["kind"], f["state"], f["skill"], tuple(f["args"]))
             for f in report.summary["facts"] if f["kind"] != "infeasible"]
    assert facts == [("guard", "pose", "guard_pose0", "Pick", ("prize", "ledge")),
                     ("guard", "support", "ledge", "Pick", ("prize", "ledge"))]
    # the plan from the root starts with the second plan's refined Pick(guard, ledge),
    # so no inner node is searched (tests/refine/test_graph.py has the case that needs
    # one)
    assert report.summary["statistics"]["replanned_from_node"] == 0
    # the second fact was learned on the plan that set the guard straight back
    second = report.summary["facts"][1]["provenance"]["plan"]
    assert second[:2] == ["Pick(guard, ledge)", "Place(guard, ledge)"]


def test_a_grasp_family_that_keeps_the_place_from_fitting_is_learned(tmp_path: Path) -> None:
    report = plan(LEARN / "deep_tub.yaml", tmp_path / "out")
    assert steps(report) == [("Pick", ("can", "crate")), ("Place", ("can", "tub"))]
    facts = report.summary["facts"]
    assert [(f["kind"], f["skill"], f["args"], f["conditions"]) for f in facts] == [
        ("infeasible", "Place", ["can", "tub"], [["held_with", "can", "side"]])]
    first = json.loads((report.bundle / "plan.json").read_text())["steps"][0]
    assert first["targets"][0]["rpy"] == [3.1416, 0.0, 1.5708]       # the top family
    assert "(pick can crate top)" in (report.bundle / "plan.pddl").read_text()


def test_jars_the_failed_queries_never_touched_are_found(tmp_path: Path) -> None:
    """A flask under a canopy behind five jars in a row (another robot than the clutter
    family's Spot): the failed picks touch jar1-jar4 only, and with those out jar5 still
    meets the arm on its way in. Blame widens to the movables the step could still meet,
    finds all five, and the plan shelves every jar before taking the flask."""
    report = plan(LEARN / "iiwa_reach_past.yaml", tmp_path / "out", seed=0)
    p = steps(report)
    assert p[-1] == ("Pick", ("flask", "bench"))
    assert {a[0] for s, a in p if s == "Place"} == {f"jar{j}" for j in range(1, 6)}
    first = [f for f in report.summary["facts"] if f["kind"] == "pose"
             and f["state"].endswith("_pose0")]
    assert sorted(f["obstructer"] for f in first) == [f"jar{j}" for j in range(1, 6)]
    assert all(f["provenance"]["widened"] == ["jar5"] for f in first)
