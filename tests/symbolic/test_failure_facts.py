"""Failure facts and support facts at the task level, solved with the real Fast Downward:
"g is infeasible while C" as CNF clauses, "while o rests on s, g is blocked", and the
kinematic predicates the compiler adds for refinement (attached, rests_on)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tasp_cli.errors import UserError
from tasp_cli.symbolic.failure import FailureFact
from tasp_cli.symbolic.obstruction import ObstructionFact, _choices
from tasp_cli.symbolic.results import SolveStatus
from tasp_cli.symbolic.task import TaskProblem

LEARN = Path(__file__).parents[2] / "problems" / "learn"
SWAP = LEARN / "bimanual_swap_hands.yaml"
GUARD = LEARN / "return_the_guard.yaml"


def plan_of(tp: TaskProblem) -> list[str]:
    res = tp.solve()
    assert res.status is SolveStatus.SOLVED, res.reason
    return [str(s) for s in res.plan]


def test_refinement_compiles_what_the_hands_hold_and_where_objects_rest() -> None:
    plain = TaskProblem.from_file(SWAP)
    assert plain.vocab.attached is None and "attached" not in plain.domain_pddl()
    tp = TaskProblem.from_file(SWAP, initial_poses=True)
    assert tp.vocab.attached == "attached" and tp.task.predicates["attached"] == (
        "object", "hand")
    grasp = tp.domain_pddl().split("(:action grasp")[1].split("(:action")[0]
    assert "(attached ?obj ?hand)" in grasp
    guard = TaskProblem.from_file(GUARD, initial_poses=True)
    assert {a for a in guard.task.init if a[0] == "rests_on"} == {
        ("rests_on", "guard", "ledge"), ("rests_on", "prize", "ledge")}
    pick = guard.domain_pddl().split("(:action pick")[1].split("(:action")[0]
    assert "(not (rests_on ?obj ledge))" in pick and "(not (rests_on ?obj stand))" in pick
    place = guard.domain_pddl().split("(:action place")[1]
    assert "(rests_on ?obj ?dst)" in place and "(not (attached ?obj))" in place


def test_a_conditional_failure_fact_makes_the_plan_swap_hands() -> None:
    tp = TaskProblem.from_file(SWAP, initial_poses=True)
    assert plan_of(tp)[0] == "Grasp(honey_pot, right)"
    tp.add_fact(FailureFact("Spread", ("spreader", "cracker", "left"),
                            (("attached", "honey_pot", "right"),), budget=6))
    p = plan_of(tp)
    assert p[0] == "Grasp(honey_pot, left)" and p[-1] == "Spread(spreader, cracker, right)"
    # the fact is conditional: with the pot in the left hand, the left may spread
    other = tp.task
    assert any(a.name.startswith("spread_guarded") for a in other.actions)


def test_a_two_atom_context_is_one_clause_and_an_empty_one_rules_the_step_out() -> None:
    tp = TaskProblem.from_file(SWAP, initial_poses=True)
    tp.add_fact(FailureFact("Grasp", ("spreader", "left"),
                            (("attached", "honey_pot", "right"), ("unmoved", "spreader"))))
    assert plan_of(tp)[:3] == ["Grasp(honey_pot, left)", "Open(honey_pot, left, right)",
                               "Grasp(spreader, right)"]
    # unconditional: with the pot in the left hand nothing opens it, and in the right
    # hand the left cannot take the spreader while it lies where it is
    tp.add_fact(FailureFact("Open", ("honey_pot", "left", "right")))
    assert tp.solve().status is SolveStatus.UNSOLVABLE


def test_clause_choices_are_minimal() -> None:
    a, b, c = ("p", "a"), ("p", "b"), ("p", "c")
    assert _choices([(a,)]) == [(a,)]
    assert _choices([(a, b), (a,)]) == [(a,)]                 # (a or b) implied by a
    assert _choices([(a, b), (c,)]) == [(a, c), (b, c)]
    assert _choices([(a, b), ()]) == []


def test_a_support_fact_blocks_again_when_the_object_comes_back() -> None:
    tp = TaskProblem.from_file(GUARD, initial_poses=True)
    assert plan_of(tp) == ["Pick(prize, ledge)", "Place(prize, stand)"]
    tp.add_fact(ObstructionFact("guard", "guard_pose0", "pose", "Pick", ("prize", "ledge")))
    back = plan_of(tp)          # lifted and set straight back: unmoved is false for good
    assert back[:2] == ["Pick(guard, ledge)", "Place(guard, ledge)"]
    tp.add_fact(ObstructionFact("guard", "ledge", "support", "Pick", ("prize", "ledge")))
    p = plan_of(tp)
    assert p[:2] == ["Pick(guard, ledge)", "Place(guard, stand)"]
    assert p[-1] == "Place(guard, ledge)" and len(p) == 6
    assert str(tp.facts[-1]) == "while guard is on ledge, Pick(prize, ledge) is blocked"


def test_facts_naming_what_the_task_lacks_are_rejected() -> None:
    tp = TaskProblem.from_file(SWAP, initial_poses=True)
    with pytest.raises(UserError, match="did you mean 'attached'"):
        tp.add_fact(FailureFact("Spread", ("spreader",), (("attachd", "honey_pot", "right"),)))
    with pytest.raises(UserError, match="unknown object 'rigth'"):
        tp.add_fact(FailureFact("Spread", ("spreader",), (("attached", "honey_pot", "rigth"),)))
    with pytest.raises(UserError, match="does not track supports"):
        tp.add_fact(ObstructionFact("spreader", "bench", "support", "Spread"))
    fact = FailureFact("Spread", ("spreader", "cracker", "left"),
                       (("attached", "honey_pot", "right"),), budget=6, provenance={"step": 4})
    assert FailureFact.from_json(fact.to_json()) == fact


def test_a_failed_walk_names_its_origin_so_another_origin_is_tried() -> None:
    spot = Path(__file__).parents[2] / "problems" / "spot_erase_board.yaml"
    tp = TaskProblem.from_file(spot, initial_poses=True)
    first = tp.solve().plan[0]
    assert first.ground.args == ("p_d1_a", "p_start")
    tp.add_fact(FailureFact("GoTo", first.ground.args))        # declared + hidden origin
    res = tp.solve()
    walks = [s.ground.args for s in res.plan if s.skill == "GoTo"]
    assert ("p_d1_a", "p_start") not in walks and any(w[0] == "p_d1_a" for w in walks)
    with pytest.raises(UserError, match="takes 2 argument"):
        tp.add_fact(FailureFact("GoTo", ("p_d1_a", "p_start", "p_c1")))


def test_named_grasp_families_are_task_level_symbols() -> None:
    tub = LEARN / "deep_tub.yaml"
    tp = TaskProblem.from_file(tub, initial_poses=True)
    v = tp.vocab
    assert v.held_with == "held_with" and dict(v.grasp_poses) == {
        ("Pick", "top"): (0,), ("Pick", "side"): (1,)}
    first = tp.solve().plan
    assert [s.skill for s in first] == ["Pick", "Place"]
    family = dict(first[0].symbols)["grasp"]
    other = "top" if family == "side" else "side"
    tp.add_fact(FailureFact("Place", ("can", "tub"), (("held_with", "can", family),)))
    again = tp.solve().plan
    assert dict(again[0].symbols)["grasp"] == other
    # a Pick fact names the family too: the other family stays allowed
    tp.add_fact(FailureFact("Pick", ("can", "crate", other)))
    assert tp.solve().status is SolveStatus.UNSOLVABLE
    # without families nothing changes: no hidden grasp, no held_with
    plain = TaskProblem.from_file(LEARN / "return_the_guard.yaml", initial_poses=True)
    assert plain.vocab.held_with is None and "grasp" not in dict(
        plain.solve().plan[0].symbols)
