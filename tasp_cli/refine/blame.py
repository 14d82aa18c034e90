"""Blame: which changeable object, in which discrete state, makes a step fail.

A step that cannot be refined is retested with one candidate changed at a time: an
articulated object switched to each of its other static models, a movable object
taken out of the world. A candidate whose change makes the step refinable is an
obstructer; the learned fact is conditional on the state it is in now (DESIGN.md
section 1). Candidates are only objects some skill can change, pre-filtered by what
the failed queries touched and by bounding-box overlap; fixed geometry is never
blamed (the step is simply infeasible there).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from tasp_cli.refine.result import StepFailure
from tasp_cli.world.scene import World

#: where a movable candidate is parked while retesting without it
_FAR = (1.0e3, 1.0e3, -1.0e3)


@dataclass(frozen=True)
class Obstruction:
    obstructer: str
    state: str                  # its current static model, or "present" for movables
    kind: str                   # "model" or "pose"
    freed_by: str               # the static model that frees the step, or "removal"
    evidence: dict[str, Any]


def candidates(world: World, failure: StepFailure, exclude: Sequence[str]) -> list[str]:
    pool = [c for c in world.movable_or_articulated()
            if c not in exclude and c not in world.attached()]
    first = [c for c in failure.colliders if c in pool]
    near = world.checker.overlapping(failure.query, [c for c in pool if c not in first]) \
        if failure.query else []
    return first + sorted(near)


def find_obstructions(world: World, failure: StepFailure, exclude: Sequence[str],
                      retest: Callable[[], bool], *, max_candidates: int = 6
                      ) -> tuple[list[Obstruction], list[str]]:
    """(obstructions, fixed colliders). ``retest`` refines the step again in the world
    as it is and says whether it succeeded; the world is restored after each trial."""
    fixed = sorted(c for c in failure.colliders
                   if c not in world.movable_or_articulated() and c in world.object_names())
    found: list[Obstruction] = []
    for name in candidates(world, failure, exclude)[:max_candidates]:
        snap = world.snapshot()
        model = world.model_of(name)
        try:
            if model is not None:
                for other in [m for m in world.models(name) if m != model]:
                    world.set_model(name, other)
                    ok = retest()
                    world.restore(snap)
                    if ok:
                        found.append(Obstruction(name, model, "model", other,
                                                 {"colliders": list(failure.colliders),
                                                  "reason": failure.reason}))
                        break
            elif world.is_movable(name):
                pos, quat = world.object_pose(name)
                world.set_object_pose(name, _FAR, quat)
                ok = retest()
                world.restore(snap)
                if ok:
                    found.append(Obstruction(name, "present", "pose", "removal",
                                             {"colliders": list(failure.colliders),
                                              "reason": failure.reason,
                                              "pose": [list(map(float, pos)),
                                                       list(map(float, quat))]}))
        finally:
            world.restore(snap)
    return found, fixed
