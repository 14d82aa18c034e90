"""Helpers for the task-level tests: paths, the issue's obstruction fact, an independent
plan check with unified-planning's own PlanValidator (so the tests never trust only our
simulator), and plan matching by skill and leading arguments."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from tasp_cli.symbolic.obstruction import ObstructionFact
from tasp_cli.symbolic.results import PlanStep
from tasp_cli.symbolic.task import TaskProblem

ROOT = Path(__file__).parents[2]
DATA = Path(__file__).parent / "data"
SPOT = ROOT / "problems" / "spot_erase_board.yaml"
BIMANUAL = ROOT / "problems" / "bimanual_peanut_butter.yaml"

#: The fact of the issue: while d1 is open, Erase(b1, e1) is blocked.
DOOR_BLOCKS_ERASE = ObstructionFact("d1", "open", "model", "Erase", ("b1", "e1"),
                                    {"source": "test", "why": "the open door covers the board"})


def up_valid(tp: TaskProblem, plan: Sequence[PlanStep]) -> bool:
    """unified-planning's PlanValidator on the problem the plan was found for."""
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.plans import ActionInstance, SequentialPlan

    from tasp_cli.symbolic.pddl import environment

    env = environment()
    problem = tp.up_problem()
    actions = [ActionInstance(problem.action(s.action),
                              [problem.object(a) for a in s.ground.args]) for s in plan]
    with env.factory.PlanValidator(problem_kind=problem.kind) as validator:
        result = validator.validate(problem, SequentialPlan(actions, env))
    return bool(result.status == ValidationResultStatus.VALID)


def names(plan: Sequence[PlanStep]) -> list[str]:
    return [str(s) for s in plan]


def index(plan: Sequence[PlanStep], skill: str, *args: str, start: int = 0) -> int:
    """Position of the first step at or after ``start`` matching skill and leading args."""
    for i in range(start, len(plan)):
        if plan[i].skill == skill and plan[i].args[:len(args)] == args:
            return i
    raise AssertionError(f"{skill}({', '.join(args)}) not in plan after step {start}: "
                         f"{names(plan)}")
