"""The joins behind obstruction guards and plan shortening, checked against brute force
on a compiled shipped task: ``possible_groundings`` is the product of the parameters'
types filtered by the static preconditions, ``rebind`` finds the first applicable
hidden symbols in product order, and shortening removes a detour."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from tasp_cli.manifest.common import param_ref
from tasp_cli.symbolic.analysis import shorten
from tasp_cli.symbolic.ir import GroundStep, applicable, ground, rebind, simulate
from tasp_cli.symbolic.task import TaskProblem

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def spot() -> TaskProblem:
    return TaskProblem.from_file(ROOT / "problems" / "spot_erase_board.yaml")


def test_possible_groundings_are_the_product_filtered_by_statics(spot: TaskProblem) -> None:
    task = spot.task
    statics = task.static_predicates()
    for action in task.actions:
        names = [param_ref(p.name) for p in action.params]
        brute = []
        for args in task.groundings(action):
            b = dict(zip(names, args, strict=True))
            if all((ground(lit, b) in task.init) != lit.negated
                   for lit in action.pre if lit.predicate in statics):
                brute.append(tuple(args))
        assert task.possible_groundings(action, statics) == brute, action.name
    goto = [a for a in task.actions if len(a.params) > a.declared]
    assert goto, "the Spot task has skills with hidden symbols (GoTo's origin)"
    assert any(len(task.possible_groundings(a, statics)) < len(list(task.groundings(a)))
               for a in goto)


def _brute_rebind(task, step, state):  # the product enumeration rebind replaced
    for action in task.actions_of(step.skill):
        if len(action.params) == len(step.args) and all(
                task.is_a(a, p.type) for a, p in zip(step.args, action.params, strict=True)) \
                and applicable(action, step.args, state):
            return action, step
    for action in task.actions_of(step.skill):
        declared = step.args[:action.declared]
        hidden = [task.objects_of(p.type) for p in action.params[action.declared:]]
        for rest in itertools.product(*hidden):
            args = (*declared, *rest)
            if all(task.is_a(a, p.type) for a, p in zip(args, action.params, strict=True)) \
                    and applicable(action, args, state):
                return action, GroundStep(step.skill, args)
    return None


def test_rebind_agrees_with_the_product_enumeration(spot: TaskProblem) -> None:
    task = spot.task
    plan = [s.ground for s in spot.solve().plan]
    states = [task.init]
    for k in range(len(plan)):
        states.append(simulate(task, plan[: k + 1])[0])
    checked = 0
    for state in states:
        for step in plan:
            got = rebind(task, step, state)
            want = _brute_rebind(task, step, state)
            assert (got is None) == (want is None), (step, sorted(state))
            if got is not None and want is not None:
                assert got[0].name == want[0].name and got[1] == want[1]
                checked += 1
    assert checked > len(plan)


def test_shortening_removes_a_detour(spot: TaskProblem) -> None:
    task = spot.task
    plan = [s.ground for s in spot.solve().plan]
    goto = next(k for k, s in enumerate(plan) if s.skill == "GoTo")
    there = plan[goto]
    # walk back to where the robot came from and to the same place again: a detour
    back = GroundStep("GoTo", (there.args[-1], there.args[0]))
    again = GroundStep("GoTo", there.args)
    longer = [*plan[: goto + 1], back, again, *plan[goto + 1:]]
    assert simulate(task, longer)[1] is None, "the detour is a valid plan"
    assert shorten(task, longer) == plan
