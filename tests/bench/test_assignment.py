"""The assignment family (benchmarks/gen/assignment.py): every size is valid and written
byte-identically twice; a failure fact on the wrong hand moves the task plan to the
other hand (real Fast Downward); N = 2 plans end to end (slow: real OMPL and PyBullet),
learning that the right hand cannot pick the item on the left."""

from __future__ import annotations

from pathlib import Path

import pytest
from bench_helpers import family, load, plan, written

from tasp_cli.symbolic.failure import FailureFact
from tasp_cli.symbolic.task import TaskProblem

ASSIGNMENT = family("assignment")


def test_interface() -> None:
    assert ASSIGNMENT.NAME == "assignment" and ASSIGNMENT.SIZE_OFFSET == 0
    assert tuple(range(1, 9)) == ASSIGNMENT.SIZES
    assert set(ASSIGNMENT.QUICK_SIZES) <= set(ASSIGNMENT.SIZES)


def test_every_size_is_valid_and_deterministic(tmp_path: Path) -> None:
    for n in ASSIGNMENT.SIZES:
        first = written("assignment", n, tmp_path / f"a{n}")
        assert set(first) == {f"assignment_{n}.yaml", "assignment_iiwa.yaml"}
        assert first == written("assignment", n, tmp_path / f"b{n}"), n
        lp = load("assignment", n, tmp_path / f"c{n}")
        items = sorted(o for o, s in lp.model.objects.items() if s.movable)
        assert items == sorted(f"item{k}" for k in range(1, n + 1))
        sides = {o: lp.model.objects[o].pose.xyz[1] for o in items}
        assert all((sides[f"item{k}"] > 0) == (k % 2 == 1) for k in range(1, n + 1))


def test_a_failure_fact_moves_the_pick_to_the_other_hand(tmp_path: Path) -> None:
    tp = TaskProblem.from_loaded(load("assignment", 2, tmp_path), initial_poses=True)
    first = [str(s) for s in tp.solve().plan]
    hand = first[0].split(", ")[1].rstrip(")")
    other = "left" if hand == "right" else "right"
    tp.add_fact(FailureFact("Pick", ("item2", hand), (("unmoved", "item2"),)))
    p = [str(s) for s in tp.solve().plan]
    assert f"Pick(item2, {other})" in p and f"Pick(item2, {hand})" not in p
    assert len(p) == len(first) == 4


@pytest.mark.slow
def test_two_items_plan_with_one_failure_fact(tmp_path: Path) -> None:
    out = plan(load("assignment", 2, tmp_path))
    assert out.status == "solved"
    picks = {s.args[0]: s.args[1] for s in out.plan if s.skill == "Pick"}
    assert picks == {"item1": "left", "item2": "right"}
    learned = [(f.skill, f.args) for f in out.facts if f.kind == "infeasible"]
    # the task planner assigns hands blindly (both right first, then, after the first
    # fact, both left): each wrong pick it tries is learned once
    assert learned and set(learned) <= {("Pick", ("item1", "right")),
                                        ("Pick", ("item2", "left"))}
    assert out.stats["failure_facts"] == len(learned)
    assert out.stats["task_plans"] == 1 + len(learned)
