"""The compiler and the abstraction function: what the task contains, and why.

Small checks on the compiled model (types, state predicates, navigation through the
door, facts read off the geometry) and on the obstruction API's input checks.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from task_helpers import BIMANUAL, DOOR_BLOCKS_ERASE, SPOT

from tasp_cli.errors import UserError
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.symbolic import abstraction
from tasp_cli.symbolic.ir import GroundStep, applicable
from tasp_cli.symbolic.obstruction import ObstructionFact
from tasp_cli.symbolic.task import TaskProblem


def test_types_objects_and_state_predicates(spot: TaskProblem) -> None:
    task = spot.task
    assert task.types["chest"] == "support" and task.types["door"] is None
    assert task.objects["p_b1"] == "location" and task.objects["e1"] == "movable"
    assert "floor" not in task.objects  # untyped bodies are geometry only
    assert {("state_closed", "d1"), ("state_closed", "c1")} <= task.init
    open_door = task.action("opendoor")
    assert [str(x) for x in open_door.pre][-1] == "state_closed($door)"
    assert {str(x) for x in open_door.eff} == {"not state_closed($door)", "state_open($door)"}


def test_goto_across_rooms_needs_the_door_open(spot: TaskProblem) -> None:
    task = spot.task
    plain, via = task.actions_of("GoTo")
    assert plain.name == "goto" and via.name == "goto_via_d1_open"
    assert [p.name for p in plain.params] == ["to", "from"] and plain.declared == 1
    assert "state_open(d1)" in [str(x) for x in via.pre]
    assert ("link", "p_start", "p_c1") in task.init
    assert ("link", "p_start", "p_b1") not in task.init
    assert ("link_via_d1_open", "p_start", "p_b1") in task.init
    assert not any(a[0].startswith("link") and a[1] == a[2] for a in task.init)
    step = GroundStep("GoTo", ("p_b1", "p_start"))
    assert not applicable(via, step.args, task.init)
    opened = (task.init - {("state_closed", "d1")}) | {("state_open", "d1")}
    assert applicable(via, step.args, opened)


def test_derived_on_from_relative_pose(spot: TaskProblem) -> None:
    assert ("on", "e1", "c1") in spot.task.init
    assert not [a for a in spot.task.init if a[0] == "on" and a[2] == "f1"]


def test_on_from_geometry(loaded: Callable[[Path], LoadedProblem]) -> None:
    p = loaded(BIMANUAL).model
    poses = abstraction.world_poses(p)
    assert all(abstraction.rests_on(p, poses, o, "table") for o in ("j0", "k0", "b0"))
    assert not abstraction.rests_on(p, poses, "table", "j0")  # j0 has no surface


def test_place_room_from_the_base_pose(loaded: Callable[[Path], LoadedProblem]) -> None:
    p = loaded(SPOT).model
    moved = p.model_copy(update={"places": {
        name: place.model_copy(update={"room": None}) for name, place in p.places.items()}})
    assert abstraction.place_rooms(moved) == abstraction.place_rooms(p)
    assert abstraction.place_rooms(p)["p_b1"] == "room_b"


def test_world_pose_through_a_frame(loaded: Callable[[Path], LoadedProblem]) -> None:
    poses = abstraction.world_poses(loaded(SPOT).model)
    # e1 sits 2 cm above the closed chest's drawer frame (-0.25, 0, 0.57) of c1 at x -3.2.
    assert poses["e1"].pos == pytest.approx([-3.45, 0.0, 0.59])
    assert poses["b1"].column(0) == pytest.approx([0.0, 1.0, 0.0], abs=1e-4)  # yaw 90 degrees


@pytest.mark.parametrize("fact, message", [
    (ObstructionFact("d1", "open", "model", "Wipe", ("b1",)), "unknown skill 'Wipe'"),
    (ObstructionFact("d1", "ajar", "model", "Erase", ("b1",)), "no static model 'ajar'"),
    (ObstructionFact("b1", "open", "model", "Erase", ("b1",)), "has no static models"),
    (ObstructionFact("d1", "open", "model", "Erase", ("e1",)), "expects a board"),
    (ObstructionFact("d1", "open", "model", "Erase", ("b1", "e1", "p_b1", "x")),
     "takes 3 argument"),
    (ObstructionFact("d1", "slot", "pose", "Erase", ()), "no placement symbols"),
])
def test_bad_facts_are_user_errors(spot: TaskProblem, fact: ObstructionFact,
                                   message: str) -> None:
    with pytest.raises(UserError, match=message):
        spot.add_fact(fact)


def test_fact_guards_only_the_named_groundings(spot: TaskProblem) -> None:
    spot.add_fact(ObstructionFact("d1", "open", "model", "erase", ("b1", "*", "p_b1")))
    assert spot.facts[0].skill == "Erase"
    task = spot.task
    names = [a.name for a in task.actions_of("Erase")]
    assert names == ["erase", "erase_guarded_1"]
    assert {a for a in task.init if a[0] == "guarded_erase_1"} == {
        ("guarded_erase_1", "b1", "e1", "p_b1")}
    assert "guarded_erase" not in {a[0] for a in spot.state_after([])}


def test_json_round_trip_of_a_fact() -> None:
    again = ObstructionFact.from_json(DOOR_BLOCKS_ERASE.to_json())
    assert again == DOOR_BLOCKS_ERASE and again.provenance == DOOR_BLOCKS_ERASE.provenance
    assert str(again) == "while d1 is open, Erase(b1, e1) is blocked"
