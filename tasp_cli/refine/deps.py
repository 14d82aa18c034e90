"""Which earlier continuous choices a step depends on (dependency-directed back-jumps).

A refined step fixes choices later steps read: a Pick fixes the grasp of what it holds,
a Place the placement of what it puts down, a navigation the base pose, a step that
leaves an arm outside every named configuration that arm's configuration. A step that
fails although nothing changeable is in the way (a wall, the robot's own other arm, an
out-of-reach target) can only be helped by changing one of the choices it read, so
refinement jumps back to the latest step that made one (conflict-directed
back-jumping), instead of giving up or retrying the same world.

What a step reads: the grasp of every object held when it starts; the placement of
every object it names, of what those stand on and of what stands on the surfaces it
names, of everything its failure names or its failed queries came near; the
configuration of every joint group and the base pose.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from tasp_cli.refine.result import Choice, ChoiceKind, StepFailure, StepRefinement
from tasp_cli.world.scene import World

#: within one step, the choice named first (a grasp explains more than where the arm
#: was left after it)
_PRIORITY = {ChoiceKind.GRASP: 0, ChoiceKind.POSE: 1, ChoiceKind.BASE: 2, ChoiceKind.CONFIG: 3}
#: a group's end configuration within this of a named one is that named one (no choice)
_NAMED_TOL = 1e-4


def made(world: World, ref: StepRefinement, step: int, named: Sequence[dict[str, float]]
         ) -> list[Choice]:
    """The choices a refined step fixed."""
    out: list[Choice] = []
    for e in ref.events:
        if e.kind == "attach":
            out.append(Choice(ChoiceKind.GRASP, e.object, step))
        elif e.kind == "detach":
            out.append(Choice(ChoiceKind.POSE, e.object, step))
    if any(s.kind == "navigate" for s in ref.segments):
        out.append(Choice(ChoiceKind.BASE, "base", step))
    for g in world.groups():
        joints = [j for j in world.group_joints(g) if j in ref.termination]
        if not joints or g == "base":
            continue
        q = _final(ref, joints)
        if not any(all(j in n for j in joints) and np.allclose(
                q, [n[j] for j in joints], atol=_NAMED_TOL) for n in named):
            out.append(Choice(ChoiceKind.CONFIG, g, step))
    return out


def _final(ref: StepRefinement, joints: Sequence[str]) -> np.ndarray:
    """Where the step left ``joints``: the end of its last segment that moves them (the
    tail back to a named configuration, when it has one), else its termination."""
    for seg in reversed(ref.segments):
        names = list(seg.joint_names)
        if len(seg.positions) and all(j in names for j in joints):
            return np.array([seg.positions[-1][names.index(j)] for j in joints])
    return np.array([ref.termination[j] for j in joints])


def setters(world: World, refs: Sequence[StepRefinement | None], upto: int,
            named: Sequence[dict[str, float]]) -> dict[tuple[ChoiceKind, str], Choice]:
    """For each choice subject, the latest step before ``upto`` that fixed it."""
    out: dict[tuple[ChoiceKind, str], Choice] = {}
    for j in range(upto):
        r = refs[j]
        if r is None:
            continue
        choices = made(world, r, j, named)
        for c in choices:
            out[(c.kind, c.subject)] = c
        # a group this step moved and left at a named configuration no longer depends
        # on where an earlier step left it
        left = {c.subject for c in choices if c.kind is ChoiceKind.CONFIG}
        for g in _moved(world, r) - left:
            out.pop((ChoiceKind.CONFIG, g), None)
    return out


def _moved(world: World, ref: StepRefinement) -> set[str]:
    joints = {j for seg in ref.segments for j in seg.joint_names}
    return {g for g in world.groups() if g != "base" and
            joints.intersection(world.group_joints(g))}


def read_by(world: World, args: Sequence[str], failure: StepFailure | None,
            known: dict[tuple[ChoiceKind, str], Choice]) -> tuple[Choice, ...]:
    """The earlier choices a step with these arguments reads, in the world as it is at
    the step's start (latest step first)."""
    names = set(world.object_names())
    named = [a for a in args if a in names]
    poses: set[str] = set(named)
    for o in named:
        poses.update(_touching(world, o))
    if failure is not None:
        poses.update(c for c in failure.colliders if c in names)
        if failure.query:
            poses.update(world.checker.overlapping(failure.query,
                                                   [n for n in names if world.is_movable(n)]))
        for sc in failure.self_contacts:
            if sc.held:
                poses.add(sc.held)
    want: set[tuple[ChoiceKind, str]] = {(ChoiceKind.GRASP, o) for o in world.attached()}
    want |= {(ChoiceKind.POSE, o) for o in poses}
    want |= {(ChoiceKind.GRASP, o) for o in poses if o in world.attached()}
    want |= {(ChoiceKind.CONFIG, g) for g in world.groups()}
    want.add((ChoiceKind.BASE, "base"))
    found = [known[k] for k in want if k in known]
    return tuple(sorted(found, key=lambda c: (-c.step, _PRIORITY[c.kind], c.subject)))


def _touching(world: World, obj: str) -> list[str]:
    """Movable objects within touching distance of ``obj`` (what it stands on, what
    stands on it)."""
    return [n for n in world.touching(obj) if world.is_movable(n)]


def named_configurations(world: World, lp: Any) -> list[dict[str, float]]:
    return [world.named_configuration(n) for n in lp.manifest.model.robot.configurations]
