"""Which earlier choices a step reads (refine/deps.py), on constructed refinements in
the Spot world (PyBullet DIRECT): the choices a refined step fixes, the latest setter of
each, and what a step that names an object (or fails near one) depends on, latest step
first. The dependency-directed back-jumps end to end are in test_dependency_backjump.py.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from worlds import open_world

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.refine.deps import made, named_configurations, read_by, setters
from tasp_cli.refine.result import (
    Choice,
    ChoiceKind,
    EventOut,
    SegmentOut,
    StepFailure,
    StepRefinement,
)

ARM = ("arm_sh0", "arm_sh1", "arm_el0", "arm_el1", "arm_wr0", "arm_wr1")
STOW = [0.0, -3.1, 3.1, 0.0, 0.0, 0.0]
REACHED = [0.3, -1.0, 1.5, 0.0, 0.2, 0.0]


@pytest.fixture()
def world(spot_lp: LoadedProblem) -> Iterator[Any]:
    yield from open_world(spot_lp)


def _arm_step(end: list[float], events: list[EventOut] | None = None) -> StepRefinement:
    path = np.array([REACHED, end])
    return StepRefinement(segments=[SegmentOut("skill", ARM, path, np.array([0.0, 1.0]))],
                          events=events or [], termination=dict(zip(ARM, end, strict=True)))


def _steps() -> list[StepRefinement | None]:
    base = ("base_x", "base_y", "base_yaw")
    nav = StepRefinement(segments=[SegmentOut("navigate", base, np.array(
        [[-1.5, 2.0, 0.0], [-2.2, 0.0, 3.14]]), np.array([0.0, 1.0]))])
    return [nav,                                                       # 0: the base pose
            _arm_step(STOW, [EventOut(0, "attach", "e1", "arm")]),     # 1: a grasp, stowed
            _arm_step(REACHED),                                        # 2: the arm left out
            None,
            _arm_step(STOW, [EventOut(0, "detach", "e1")])]            # 4: placed, stowed


def test_a_step_fixes_its_grasps_placements_base_and_unnamed_configurations(world: Any,
                                                                            spot_lp: Any
                                                                            ) -> None:
    named = named_configurations(world, spot_lp)
    refs = _steps()
    assert made(world, refs[0], 0, named) == [Choice(ChoiceKind.BASE, "base", 0)]
    assert made(world, refs[1], 1, named) == [Choice(ChoiceKind.GRASP, "e1", 1)]
    assert made(world, refs[2], 2, named) == [Choice(ChoiceKind.CONFIG, "arm", 2)]
    assert made(world, refs[4], 4, named) == [Choice(ChoiceKind.POSE, "e1", 4)]


def test_the_latest_setter_of_each_choice_counts(world: Any, spot_lp: Any) -> None:
    named = named_configurations(world, spot_lp)
    refs = _steps()
    before = setters(world, refs, 3, named)
    assert before == {(ChoiceKind.BASE, "base"): Choice(ChoiceKind.BASE, "base", 0),
                      (ChoiceKind.GRASP, "e1"): Choice(ChoiceKind.GRASP, "e1", 1),
                      (ChoiceKind.CONFIG, "arm"): Choice(ChoiceKind.CONFIG, "arm", 2)}
    # step 4 moved the arm back to stow: the arm no longer depends on step 2
    after = setters(world, refs, 5, named)
    assert (ChoiceKind.CONFIG, "arm") not in after
    assert after[(ChoiceKind.POSE, "e1")] == Choice(ChoiceKind.POSE, "e1", 4)


def test_a_step_reads_the_placement_of_what_rests_in_what_it_names(world: Any) -> None:
    known = {(ChoiceKind.BASE, "base"): Choice(ChoiceKind.BASE, "base", 0),
             (ChoiceKind.POSE, "e1"): Choice(ChoiceKind.POSE, "e1", 2),
             (ChoiceKind.GRASP, "e1"): Choice(ChoiceKind.GRASP, "e1", 2)}
    # the eraser lies in the chest's drawer: a step on the chest reads where it is
    assert read_by(world, ["c1", "p_c1"], None, known) == (
        Choice(ChoiceKind.POSE, "e1", 2), Choice(ChoiceKind.BASE, "base", 0))
    # the board has nothing on it: only the base pose
    assert read_by(world, ["b1"], None, known) == (Choice(ChoiceKind.BASE, "base", 0),)
    # a failure that names the eraser makes its placement read too
    hit = StepFailure("blocked", colliders=("e1",))
    assert read_by(world, ["b1"], hit, known)[0] == Choice(ChoiceKind.POSE, "e1", 2)
    # held, its grasp is read (its placement only if the step names it or fails on it)
    world.attach("e1", "arm")
    assert read_by(world, ["b1"], None, known) == (
        Choice(ChoiceKind.GRASP, "e1", 2), Choice(ChoiceKind.BASE, "base", 0))
    # within one step, the grasp comes before the placement
    assert read_by(world, ["b1"], hit, known)[:2] == (
        Choice(ChoiceKind.GRASP, "e1", 2), Choice(ChoiceKind.POSE, "e1", 2))
