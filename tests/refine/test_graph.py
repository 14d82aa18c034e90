"""The refinement graph (refine/loop.py): after a failure that taught something, the
next task plan keeps the failed plan's refined prefix: the root's plan when it starts
with it, else a plan searched from the deepest node the new facts leave valid, when it
is no longer. Real Fast Downward and a real PyBullet world; no motion is planned."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from tasp_cli.manifest.load import load_problem
from tasp_cli.refine.atam import _Clock
from tasp_cli.refine.loop import Loop
from tasp_cli.refine.settings import RefineSettings
from tasp_cli.symbolic.failure import FailureFact
from tasp_cli.symbolic.obstruction import ObstructionFact
from tasp_cli.world.scene import World

ROOT = Path(__file__).parents[2]
GUARD = ROOT / "problems" / "learn" / "return_the_guard.yaml"
BLOCKED = ("prize", "ledge")


def _loop(problem: Path, replan: str) -> Loop:
    lp = load_problem(problem)
    return Loop(lp, RefineSettings(replan=replan), lambda _m: None, None, _Clock(None),
                World.from_problem(lp))


def _wrong_hand(loop: Loop, plan: tuple[Any, ...]) -> int:
    """Teach that the first pick with the wrong hand fails, as refinement would (odd
    items lie on the left, even ones on the right); return its step."""
    k = next(i for i, s in enumerate(plan) if s.skill == "Pick" and
             (int(s.args[0][4:]) % 2 == 1) == (s.args[1] == "right"))
    s = plan[k]
    loop.tp.add_fact(FailureFact("Pick", tuple(s.args), (("unmoved", s.args[0]),)))
    return k


def test_an_inner_node_keeps_refined_steps_the_root_plan_reorders(tmp_path: Path) -> None:
    sys.path.insert(0, str(ROOT))
    from benchmarks.gen import assignment

    loop = _loop(assignment.write(4, tmp_path), "graph")
    with loop.world:
        plan = tuple(loop.tp.solve().plan)
        for _ in range(2):               # the first two failures, replanned from the root
            _wrong_hand(loop, plan)
            plan = tuple(loop.tp.solve().plan)
        k = _wrong_hand(loop, plan)      # the third one: the root's plan reorders it all
        root = tuple(loop.tp.solve().plan)
        assert str(root[0]) != str(plan[0])
        loop.frontier = (plan, k)
        _res, nxt = loop._next_plan()
    assert loop.stats["replanned_from_node"] == 1
    assert [str(s) for s in nxt[:k]] == [str(s) for s in plan[:k]] and k >= 2
    assert len(nxt) == len(root) and loop.tp.validate(nxt)


def test_when_the_root_plan_keeps_the_prefix_no_node_is_searched() -> None:
    loop = _loop(GUARD, "graph")
    with loop.world:
        loop.tp.add_fact(ObstructionFact("guard", "guard_pose0", "pose", "Pick", BLOCKED))
        second = tuple(loop.tp.solve().plan)   # lifts the guard, sets it straight back
        assert [str(s) for s in second[:2]] == ["Pick(guard, ledge)", "Place(guard, ledge)"]
        loop.tp.add_fact(ObstructionFact("guard", "ledge", "support", "Pick", BLOCKED))
        loop.frontier = (second, 2)            # the pick of the prize failed again
        _res, plan = loop._next_plan()
    assert [str(s) for s in plan] == [
        "Pick(guard, ledge)", "Place(guard, stand)", "Pick(prize, ledge)",
        "Place(prize, stand)", "Pick(guard, stand)", "Place(guard, ledge)"]
    assert loop.stats["replanned_from_node"] == 0 and loop.frontier is None


def test_replanning_from_the_root_ignores_the_graph(tmp_path: Path) -> None:
    sys.path.insert(0, str(ROOT))
    from benchmarks.gen import assignment

    loop = _loop(assignment.write(4, tmp_path), "root")
    with loop.world:
        plan = tuple(loop.tp.solve().plan)
        k = _wrong_hand(loop, plan)
        loop.frontier = (plan, k)
        res, nxt = loop._next_plan()
    assert nxt == tuple(res.plan) and loop.stats["replanned_from_node"] == 0
