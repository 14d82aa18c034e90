"""Task plans of the shipped scenarios, with and without the open-door obstruction fact.

Real Fast Downward on the compiled tasks; every plan is also checked by unified-planning's
PlanValidator on the same task (facts included), independently of our simulator.
"""

from __future__ import annotations

import importlib.util

import pytest
from task_helpers import DOOR_BLOCKS_ERASE, index, names, up_valid

from tasp_cli.symbolic.results import SolveStatus
from tasp_cli.symbolic.task import TaskProblem


def test_spot_plan_is_optimal_and_monotonic(spot: TaskProblem) -> None:
    result = spot.solve()
    assert result.status is SolveStatus.SOLVED and result.stats.optimal
    plan = result.plan
    assert len(plan) == 7, names(plan)
    assert [s.skill for s in plan].count("GoTo") == 3
    assert not [s for s in plan if s.skill == "CloseDoor"]
    assert [s.skill for s in plan].count("Pick") == 1
    assert index(plan, "OpenDoor", "d1") < index(plan, "GoTo", "p_b1") < index(plan, "Erase")
    assert spot.validate(plan) and up_valid(spot, plan)


def test_bimanual_plan(bimanual: TaskProblem) -> None:
    result = bimanual.solve()
    assert result.status is SolveStatus.SOLVED
    plan = result.plan
    assert [s.skill for s in plan] == ["Grasp", "Open", "Grasp", "Scoop", "Spread"]
    jar_hand = plan[0].args[1]
    assert plan[0].args[0] == "j0" and plan[1].args == ("j0", jar_hand, plan[2].args[1])
    assert plan[2].args[0] == "k0" and plan[2].args[1] != jar_hand
    assert plan[3].args[:2] == ("k0", "j0") and plan[4].args[:2] == ("k0", "b0")
    assert up_valid(bimanual, plan)


def test_open_door_fact_makes_the_plan_non_monotonic(spot: TaskProblem) -> None:
    spot.add_fact(DOOR_BLOCKS_ERASE)
    result = spot.solve()
    assert result.status is SolveStatus.SOLVED
    plan = result.plan
    assert len(plan) <= 14, names(plan)
    first_pick = index(plan, "Pick", "e1")
    assert index(plan, "OpenDrawer", "c1") < first_pick
    assert index(plan, "OpenDoor", "d1") < index(plan, "Place", "e1", "f1")
    place = index(plan, "Place", "e1", "f1", start=first_pick)
    close = index(plan, "CloseDoor", "d1", start=place)
    pick_again = index(plan, "Pick", "e1", start=close)
    index(plan, "Erase", "b1", start=pick_again)
    assert [s.skill for s in plan].count("GoTo") <= 7
    assert up_valid(spot, plan)


def test_fact_blocks_only_while_the_door_is_open(spot: TaskProblem) -> None:
    plan = spot.solve().plan
    spot.add_fact(DOOR_BLOCKS_ERASE)
    erase = index(plan, "Erase")
    before = spot.state_after(plan[:erase])
    step = plan[erase]
    assert not spot.applicable(step, before)  # door open: blocked
    opened, closed = ("state_open", "d1"), ("state_closed", "d1")
    shut = (before - {opened}) | {closed}
    assert spot.applicable(step, shut)  # door closed: free
    assert not spot.applicable(step, (shut - {closed}) | {opened})  # open again: blocked
    other = next(s for s in plan if s.skill == "GoTo")
    assert spot.applicable(other, spot.task.init)  # other skills are untouched


def test_fact_blocks_again_when_the_door_reopens(variant) -> None:  # type: ignore[no-untyped-def]
    tp = variant("spot_return")
    tp.add_fact(DOOR_BLOCKS_ERASE)
    result = tp.solve()
    assert result.status is SolveStatus.SOLVED
    plan = result.plan
    close = index(plan, "CloseDoor", "d1")
    erase = index(plan, "Erase", "b1", start=close)
    reopen = index(plan, "OpenDoor", "d1", start=erase)
    assert plan[-1].skill == "GoTo" and plan[-1].args == ("p_start",)
    for k in range(len(plan) + 1):  # the door is closed at the Erase, open at the end
        state = tp.state_after(plan[:k])
        if k == erase:
            assert ("state_closed", "d1") in state
    assert ("state_open", "d1") in tp.state_after(plan)
    # Erasing after the door was reopened is blocked again (same robot place and hand).
    erase_step = plan[erase]
    state = tp.state_after(plan[:reopen + 1])
    probe = (state - {("robot_at", a) for a in tp.task.objects}) | {("robot_at", "p_b1"),
                                                                    ("holding", "e1"),
                                                                    ("dirty", "b1")}
    assert not tp.applicable(erase_step, probe)
    assert tp.applicable(erase_step, (probe - {("state_open", "d1")}) |
                         {("state_closed", "d1")})
    assert up_valid(tp, plan)


def test_fact_at_a_plan_step_stays_in_its_node(spot: TaskProblem) -> None:
    plan = spot.solve().plan
    erase = index(plan, "Erase")
    node = spot.at_step(plan, erase)
    fact = node.add_fact(DOOR_BLOCKS_ERASE)
    assert fact.provenance["context"] == {"plan": names(plan), "step": erase}
    assert fact.provenance["source"] == "test"
    assert spot.facts == ()
    replan = node.solve()
    assert replan.status is SolveStatus.SOLVED
    skills = [s.skill for s in replan.plan]
    assert skills[-1] == "Erase" and "CloseDoor" in skills and "Place" in skills
    assert len(replan.plan) == 8, names(replan.plan)
    full = (*plan[:erase], *replan.plan)
    assert node.validate(replan.plan) and up_valid(node, replan.plan)
    spot.add_fact(DOOR_BLOCKS_ERASE)
    assert spot.validate(full)  # the spliced plan is valid from the root with the fact


def test_same_fact_is_kept_once(spot: TaskProblem) -> None:
    spot.add_fact(DOOR_BLOCKS_ERASE)
    spot.add_fact(DOOR_BLOCKS_ERASE)
    assert len(spot.facts) == 1
    assert spot.facts[0].provenance["context"] == "root"


def test_pose_fact_with_placement_symbols(variant) -> None:  # type: ignore[no-untyped-def]
    from tasp_cli.symbolic.obstruction import ObstructionFact

    tp = variant("spot_two_slots")
    assert tp.vocab.at_pose and set(tp.vocab.symbols) == {"e1_pose0", "c1_slot1", "f1_slot1",
                                                        "f1_slot2"}
    tp.add_fact(DOOR_BLOCKS_ERASE)
    plan = tp.solve().plan
    place = plan[index(plan, "Place", "e1", "f1")]
    assert str(place) == "Place(e1, f1, p_f1)"  # the slot is a hidden symbol
    slot = dict(place.symbols)["slot"]
    other = ({"f1_slot1", "f1_slot2"} - {slot}).pop()
    tp.add_fact(ObstructionFact("e1", slot, "pose", "CloseDoor", ("d1",), {}))
    plan = tp.solve().plan
    assert dict(plan[index(plan, "Place", "e1", "f1")].symbols)["slot"] == other
    assert up_valid(tp, plan)


def test_satisficing_search_is_shortened(spot: TaskProblem) -> None:
    spot.add_fact(DOOR_BLOCKS_ERASE)
    result = spot.solve("lama-first")
    assert result.status is SolveStatus.SOLVED and not result.stats.optimal
    assert result.stats.shortened_from is None or result.stats.shortened_from > len(result.plan)
    assert len(result.plan) <= 14 and spot.validate(result.plan) and up_valid(spot, result.plan)


def test_time_limit_is_a_status(spot: TaskProblem) -> None:
    assert spot.solve(time_limit=0.0).status is SolveStatus.TIMEOUT
    # 1 ms: less than any translation or search takes, even with the translator process
    # warm from an earlier solve (a warm solve of this task takes ~0.04 s): killed mid-run
    during = spot.solve(time_limit=0.001)
    assert during.status is SolveStatus.TIMEOUT and during.plan == ()


def test_unsolvable_names_the_literal(variant) -> None:  # type: ignore[no-untyped-def]
    result = variant("spot_unreachable").solve()
    assert result.status is SolveStatus.UNSOLVABLE
    assert "near(p_f1, c1)" in result.reason and "no skill achieves" in result.reason


@pytest.mark.skipif(importlib.util.find_spec("up_pyperplan") is None,
                    reason="up-pyperplan is not installed")
def test_pyperplan_with_negative_preconditions_compiled_away(spot: TaskProblem) -> None:
    result = spot.solve("pyperplan")
    assert result.status is SolveStatus.SOLVED
    assert not [s for s in result.plan if s.skill == "CloseDoor"]
    assert up_valid(spot, result.plan)
