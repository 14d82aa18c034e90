"""Blame: which changeable object, in which discrete state, makes a step fail.

A step that cannot be refined is retested with candidates changed: an articulated
object switched to each of its other static models, one at a time; the movable
candidates taken out of the world together, then each put back alone (several movable
objects often block one step together). A candidate whose change makes the step
refinable is an obstructer; the learned fact is conditional on the state it is in now
(docs/refinement.md). Candidates are only objects some skill can change, pre-filtered
by what the failed queries touched and by bounding-box overlap; fixed geometry is never
blamed (the step is simply infeasible there).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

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


def wider(world: World, failure: StepFailure, exclude: Sequence[str],
          first: Sequence[str]) -> list[str]:
    """The movables not in ``first`` that the step could still meet, nearest the failed
    queries first: what the arm passes over on its way is not always in the boxes round
    its targets, nor among the contacts a failed query reports."""
    centre = np.mean([(np.asarray(lo, float) + np.asarray(hi, float)) / 2
                      for lo, hi in failure.query], axis=0) if failure.query else np.zeros(3)

    def distance(name: str) -> float:
        lo, hi = world.aabb(name, None)
        return float(np.linalg.norm((np.asarray(lo) + np.asarray(hi)) / 2 - centre))

    rest = [c for c in world.movable_or_articulated()
            if c not in exclude and c not in first and c not in world.attached()
            and world.model_of(c) is None and world.is_movable(c)]
    return sorted(rest, key=lambda c: (distance(c), c))


def find_obstructions(world: World, failure: StepFailure, exclude: Sequence[str],
                      retest: Callable[[], bool], *, max_candidates: int = 8,
                      max_movables: int = 32) -> tuple[list[Obstruction], list[str]]:
    """(obstructions, fixed colliders). ``retest`` refines the step again in the world
    as it is and says whether it succeeded; the world is restored after each trial.
    ``max_candidates`` bounds the articulated candidates (a retest per other model),
    ``max_movables`` the movables (one retest for all of them, one per obstructer)."""
    fixed = sorted(c for c in failure.colliders
                   if c not in world.movable_or_articulated() and c in world.object_names())
    found: list[Obstruction] = []
    movables: list[str] = []
    articulated = 0
    for name in candidates(world, failure, exclude):
        model = world.model_of(name)
        if model is None:
            if world.is_movable(name) and len(movables) < max_movables:
                movables.append(name)
            continue
        articulated += 1
        if articulated > max_candidates:
            continue
        snap = world.snapshot()
        try:
            for other in [m for m in world.models(name) if m != model]:
                world.set_model(name, other)
                ok = retest()
                world.restore(snap)
                if ok:
                    found.append(Obstruction(name, model, "model", other,
                                             {"colliders": list(failure.colliders),
                                              "reason": failure.reason}))
                    break
        finally:
            world.restore(snap)
    more = wider(world, failure, exclude, movables)[:max(0, max_movables - len(movables))]
    found += _movable_obstructers(world, movables, failure, retest, more)
    return found, fixed


def _frees_alone(world: World, snap: Any, name: str, out_except: Callable[[str], None],
                 retest: Callable[[], bool]) -> bool:
    """Whether the step refines with every candidate out but ``name``: if so, ``name``
    does not block it on its own."""
    out_except(name)
    ok = retest()
    world.restore(snap)
    return ok


def _fact(name: str, names: Sequence[str], pose: Any, failure: StepFailure,
          widened: list[str]) -> Obstruction:
    """The obstruction "while ``name`` is where it is, the step is blocked", with how it
    was shown."""
    pos, quat = pose
    return Obstruction(name, "present", "pose", "removal",
                       {"colliders": list(failure.colliders), "reason": failure.reason,
                        "test": "alone" if len(names) > 1 else "removal",
                        "with_out": [n for n in names if n != name],
                        **({"widened": widened} if widened else {}),
                        "pose": [list(map(float, pos)), list(map(float, quat))]})


def _movable_obstructers(world: World, names: Sequence[str], failure: StepFailure,
                         retest: Callable[[], bool], more: Sequence[str] = ()
                         ) -> list[Obstruction]:
    """Movable candidates that block the step each on its own.

    Several movables often block one step together (cans in a row in front of the one
    to pick): taking any single one out frees nothing. So all are taken out at once
    first; if the step is then refinable, each is put back *alone* (the others still
    out): one whose presence alone makes the step fail is an obstructer on its own, and
    "while o is where it is, the step is blocked" holds whatever the others do. Movables
    that block only jointly (each leaves a gap the other closes) yield no fact: a
    conjunction of conditions is not a fact this version encodes.

    When taking ``names`` out does not free the step and the failure met something,
    ``more`` (the movables it could still meet) are taken out with them, and the test
    goes on over the union."""
    if not names and not more:
        return []
    snap = world.snapshot()
    poses = {n: world.object_pose(n) for n in [*names, *more]}

    def out_except(keep: str | None) -> None:
        for n in names:
            if n != keep:
                world.set_object_pose(n, _FAR, poses[n][1])

    try:
        ok = False
        if names:
            out_except(None)
            ok = retest()
            world.restore(snap)
        widened: list[str] = []
        # only a failure that met something is worth widening: out of reach, no
        # object taken away brings the target closer
        if not ok and more and failure.colliders:
            names, widened = [*names, *more], list(more)
            out_except(None)
            ok = retest()
            world.restore(snap)
        if not ok:
            return []
        return [_fact(name, names, poses[name], failure, widened) for name in names
                if len(names) == 1 or not _frees_alone(world, snap, name, out_except, retest)]
    finally:
        world.restore(snap)
