"""The refinement graph (refine/loop.py): after a failure that taught something, the
next task plan is searched from the deepest node of the failed plan whose state the new
facts leave valid, and kept when it is no longer than the plan from the root. Real Fast
Downward and a real PyBullet world; no motion is planned here."""

from __future__ import annotations

from pathlib import Path

from tasp_cli.manifest.load import load_problem
from tasp_cli.refine.atam import _Clock
from tasp_cli.refine.loop import Loop
from tasp_cli.refine.settings import RefineSettings
from tasp_cli.symbolic.obstruction import ObstructionFact
from tasp_cli.world.scene import World

GUARD = Path(__file__).parents[2] / "problems" / "learn" / "return_the_guard.yaml"
BLOCKED = ("prize", "ledge")


def _after_two_failures(replan: str) -> tuple[Loop, tuple[object, ...], World]:
    lp = load_problem(GUARD)
    settings = RefineSettings(replan=replan)
    world = World.from_problem(lp)
    loop = Loop(lp, settings, lambda _m: None, None, _Clock(None), world)
    loop.tp.add_fact(ObstructionFact("guard", "guard_pose0", "pose", "Pick", BLOCKED))
    res = loop.tp.solve()
    second = tuple(res.plan)          # lifts the guard and sets it straight back
    assert [str(s) for s in second[:2]] == ["Pick(guard, ledge)", "Place(guard, ledge)"]
    loop.tp.add_fact(ObstructionFact("guard", "ledge", "support", "Pick", BLOCKED))
    loop.frontier = (second, 2)       # the pick of the prize failed again
    return loop, second, world


def test_the_next_plan_keeps_the_refined_prefix_of_the_failed_one() -> None:
    loop, second, world = _after_two_failures("graph")
    with world:
        _res, plan = loop._next_plan()
    # the node before step 2 (guard in hand) is the deepest whose plan is no longer
    # than the root's: before step 3 the guard is back on the ledge, 8 steps in all
    assert plan[0] == second[0] and loop.stats["replanned_from_node"] == 1
    assert [str(s) for s in plan] == [
        "Pick(guard, ledge)", "Place(guard, stand)", "Pick(prize, ledge)",
        "Place(prize, stand)", "Pick(guard, stand)", "Place(guard, ledge)"]
    assert loop.tp.validate(plan) and loop.frontier is None


def test_replanning_from_the_root_ignores_the_graph() -> None:
    loop, _second, world = _after_two_failures("root")
    with world:
        res, plan = loop._next_plan()
    assert plan == tuple(res.plan) and loop.stats["replanned_from_node"] == 0
    assert len(plan) == 6
