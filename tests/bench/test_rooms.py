"""The rooms family (benchmarks/gen/rooms.py): every size is a valid problem written
byte-identically twice, and the smallest one plans to the non-monotonic plan the family
is about (each door closed behind the robot, learned from the open door's obstruction)."""

from __future__ import annotations

from pathlib import Path

import pytest
from bench_helpers import family, load, plan, written

from tasp_cli.refine.loop import refine_problem
from tasp_cli.refine.settings import RefineSettings

ROOMS = family("rooms")


def test_interface() -> None:
    assert ROOMS.NAME == "rooms" and ROOMS.SIZE_OFFSET == 0
    assert ROOMS.SIZES == (2, 3, 4, 6, 8, 12, 16, 24, 32)
    assert set(ROOMS.QUICK_SIZES) <= set(ROOMS.SIZES)


def test_every_size_is_valid_and_deterministic(tmp_path: Path) -> None:
    for n in ROOMS.SIZES:
        first = written("rooms", n, tmp_path / f"a{n}")
        assert first == written("rooms", n, tmp_path / f"b{n}"), n
        lp = load("rooms", n, tmp_path / f"c{n}")      # validated, cross-references too
        p = lp.model
        doors = sorted(o for o, spec in p.objects.items() if spec.type == "door")
        assert doors == sorted(f"d{i}" for i in range(1, n)), n
        assert len(p.rooms) == n and len(p.passages) == n - 1
        assert all(ps.door == f"d{i}" and ps.when == "open"
                   for i, ps in enumerate(p.passages, start=1))


def test_two_rooms_close_the_door_behind(tmp_path: Path) -> None:
    out = plan(load("rooms", 2, tmp_path))
    assert out.status == "solved"
    steps = [str(s) for s in out.plan]
    assert steps == ["GoTo(p_d1_a)", "OpenDoor(d1, p_d1_a)", "GoTo(p_d1_b)",
                     "CloseDoor(d1, p_d1_b)", "GoTo(p_f1)", "Pick(e1, f1, p_f1)",
                     "GoTo(p_b1)", "Erase(b1, e1, p_b1)"]
    [fact] = out.facts
    assert (fact.obstructer, fact.state, fact.kind, fact.skill) == ("d1", "open", "model",
                                                                      "Erase")
    assert out.stats["task_plans"] == 2


@pytest.mark.slow
def test_more_doors_than_the_task_plan_budget(tmp_path: Path) -> None:
    """Four rooms need four task plans (one door learned by each failure); with a budget
    of two, the plans that taught a new obstruction fact do not count, so it solves, the
    three doors closed behind the robot, and no budget retry was needed."""
    lp = load("rooms", 4, tmp_path)
    out = refine_problem(lp, RefineSettings(seed=0, max_task_plans=2))
    assert out.status == "solved"
    assert out.stats["task_plans"] == 4 and out.stats["budget_retries"] == 0
    closes = [str(s) for s in out.plan if s.skill == "CloseDoor"]
    assert [c.split("(")[1].split(",")[0] for c in closes] == ["d1", "d2", "d3"]
    # with learning of obstructions bounded to one fact, the budget binds again
    capped = refine_problem(lp, RefineSettings(seed=0, max_task_plans=2, max_facts=1))
    assert capped.status != "solved"


@pytest.mark.slow
def test_the_budget_retry_keeps_obstruction_facts(tmp_path: Path) -> None:
    """Obstruction facts were shown (the changed world freed the step): the retry before
    exit 4 drops only the failure facts learned under a sample budget."""
    from tasp_cli.refine.atam import _Clock
    from tasp_cli.refine.loop import Loop
    from tasp_cli.symbolic.failure import FailureFact
    from tasp_cli.symbolic.obstruction import ObstructionFact
    from tasp_cli.world.scene import World

    lp = load("rooms", 2, tmp_path)
    settings = RefineSettings(seed=0)
    with World.from_problem(lp) as world:
        loop = Loop(lp, settings, lambda _m: None, None, _Clock(None, None), world)
        shown = loop.tp.add_fact(ObstructionFact("d1", "open", "model", "Erase",
                                                 ("b1", "e1", "p_b1")))
        guess = loop.tp.add_fact(FailureFact(skill="Pick", args=("e1", "f1", "p_f1"),
                                             conditions=(("state_open", "d1"),), budget=6))
        assert set(loop.tp.facts) == {shown, guess}
        assert loop._revisit("test")
        assert list(loop.tp.facts) == [shown]
        assert loop.ref.settings.samples_per_step == 2 * settings.samples_per_step
