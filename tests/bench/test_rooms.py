"""The rooms family (benchmarks/gen/rooms.py): every size is a valid problem written
byte-identically twice, and the smallest one plans to the non-monotonic plan the family
is about (each door closed behind the robot, learned from the open door's obstruction)."""

from __future__ import annotations

from pathlib import Path

from bench_helpers import family, load, plan, written

ROOMS = family("rooms")


def test_interface() -> None:
    assert ROOMS.NAME == "rooms" and ROOMS.SIZE_OFFSET == 0
    assert tuple(range(2, 9)) == ROOMS.SIZES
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
