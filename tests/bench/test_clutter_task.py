"""Movable-obstruction facts at the task level, compiled and solved with the real Fast
Downward: an object's initial pose is a condition ("while c1 is at c1_pose0"), true
until a skill takes the object, through ``unmoved`` without placement symbols or
through ``at_pose`` with them."""

from __future__ import annotations

from pathlib import Path

import pytest
from bench_helpers import ROOT, load

from tasp_cli.errors import UserError
from tasp_cli.manifest.load import load_problem
from tasp_cli.symbolic.obstruction import ObstructionFact, pose_symbol
from tasp_cli.symbolic.results import SolveStatus
from tasp_cli.symbolic.task import TaskProblem


def _blocks(tp: TaskProblem, *objs: str) -> None:
    for o in objs:
        tp.add_fact(ObstructionFact(o, f"{o}_pose0", "pose", "Pick", ("t", "shelf"),
                                    {"source": "test"}))


def test_initial_poses_are_opt_in(tmp_path: Path) -> None:
    lp = load("clutter", 2, tmp_path)
    plain = TaskProblem.from_loaded(lp)
    assert plain.vocab.unmoved is None and not plain.vocab.initial
    assert "unmoved" not in plain.domain_pddl()
    tp = TaskProblem.from_loaded(lp, initial_poses=True)
    assert tp.vocab.unmoved == "unmoved" and tp.vocab.at_pose is None
    assert dict(tp.vocab.initial) == {"c1": "c1_pose0", "c2": "c2_pose0", "t": "t_pose0"}
    assert {a for a in tp.task.init if a[0] == "unmoved"} == {
        ("unmoved", "c1"), ("unmoved", "c2"), ("unmoved", "t")}
    # taking an object is what makes it moved; placing it does not undo that
    assert "(not (unmoved ?obj))" in tp.domain_pddl().split("(:action pick")[1].split(
        "(:action")[0]
    assert "unmoved" not in tp.domain_pddl().split("(:action place")[1]
    # without facts the plan is the same either way
    assert [str(s) for s in tp.solve().plan] == [str(s) for s in plain.solve().plan] == [
        "Pick(t, shelf)"]


def test_facts_make_the_plan_clear_the_blocks_first(tmp_path: Path) -> None:
    tp = TaskProblem.from_loaded(load("clutter", 2, tmp_path), initial_poses=True)
    _blocks(tp, "c1", "c2")
    assert "(not (unmoved c1)) (not (unmoved c2))" in tp.domain_pddl()
    res = tp.solve()
    assert res.status is SolveStatus.SOLVED and res.stats.optimal
    steps = [str(s) for s in res.plan]
    assert len(steps) == 5 and steps[-1] == "Pick(t, shelf)"
    assert sorted(steps[:4]) == ["Pick(c1, shelf)", "Pick(c2, shelf)", "Place(c1, side)",
                                 "Place(c2, side)"]
    assert tp.validate(res.plan)


def test_a_pose_fact_blocks_only_while_the_object_is_unmoved(tmp_path: Path) -> None:
    tp = TaskProblem.from_loaded(load("clutter", 1, tmp_path), initial_poses=True)
    _blocks(tp, "c1")
    plan = tp.solve().plan
    assert [str(s) for s in plan] == ["Pick(c1, shelf)", "Place(c1, side)", "Pick(t, shelf)"]
    start = tp.state_after(())
    assert pose_symbol(tp.vocab, start, "c1") == "c1_pose0"
    assert not tp.applicable(plan[2], start)    # Pick(t) first: blocked by c1
    after = tp.state_after(plan[:2])
    assert pose_symbol(tp.vocab, after, "c1") is None   # moved: no symbol names it now
    assert tp.applicable(plan[2], after)
    # the fact is kept (conditional, never deleted): a node after the move still has it
    node = tp.at_step(plan, 2)
    assert node.facts == tp.facts and [str(s) for s in node.solve().plan] == [
        "Pick(t, shelf)"]


def test_pose_facts_are_checked(tmp_path: Path) -> None:
    tp = TaskProblem.from_loaded(load("clutter", 1, tmp_path), initial_poses=True)
    with pytest.raises(UserError, match=r"not the initial pose of 'c1'.*c1_pose0"):
        tp.add_fact(ObstructionFact("c1", "c1_pose1", "pose", "Pick", ("t",)))
    with pytest.raises(UserError, match="no skill takes it"):
        tp.add_fact(ObstructionFact("shelf", "shelf_pose0", "pose", "Pick", ("t",)))
    plain = TaskProblem.from_loaded(load("clutter", 1, tmp_path / "plain"))
    with pytest.raises(UserError, match="no placement symbols"):
        plain.add_fact(ObstructionFact("c1", "c1_pose0", "pose", "Pick", ("t",)))


def test_with_placement_symbols_the_initial_pose_is_a_symbol() -> None:
    lp = load_problem(ROOT / "tests" / "symbolic" / "data" / "spot_two_slots.yaml")
    tp = TaskProblem.from_loaded(lp, initial_poses=True)
    assert tp.vocab.unmoved is None and tp.vocab.at_pose is not None
    assert dict(tp.vocab.initial) == {"e1": "e1_pose0"}
    assert pose_symbol(tp.vocab, tp.state_after(()), "e1") == "e1_pose0"
    # while e1 lies at its initial pose, opening the door is blocked: the plan moves it
    tp.add_fact(ObstructionFact("e1", "e1_pose0", "pose", "OpenDoor", ("d1",)))
    plan = tp.solve().plan
    k = next(i for i, s in enumerate(plan) if s.skill == "OpenDoor")
    moved = tp.state_after(plan[:k])
    sym = pose_symbol(tp.vocab, moved, "e1")
    assert sym != "e1_pose0" and (sym is None or sym in tp.vocab.symbols)
    assert any(s.skill == "Pick" and s.args[0] == "e1" for s in plan[:k])
