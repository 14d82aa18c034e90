"""Arm motions for CIPs on a world: planned free motions and straight approach/retreat.

Why separate from cip.py: a CIP strings together several motion queries (head to a
pre-pose, a straight approach, the skill's nominal motion, a straight retreat, a
planned motion to a named configuration); each is one of the two kinds here, with
the contacts it may make stated explicitly (the gripper on the object it grasps,
the eraser on the board) rather than by switching collision checking off.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from contextlib import nullcontext
from typing import Any

import numpy as np

from tasp_cli.motion.planner import MotionProblem, PlannerSettings, plan_motion
from tasp_cli.motion.result import MotionResult
from tasp_cli.motion.space import JointSpace
from tasp_cli.motion.timing import time_parameterize
from tasp_cli.refine.result import SegmentOut
from tasp_cli.world.scene import World


def allowing(world: World, pairs: Iterable[tuple[str, str]]) -> Any:
    pairs = list(pairs)
    return world.checker.allowed(pairs) if pairs else nullcontext()


def problem_for(world: World, joints: Sequence[str]) -> MotionProblem:
    lo, hi = world.joint_limits(list(joints))
    space = JointSpace(tuple(joints), lo, hi)
    valid = world.checker.validity_fn(list(joints))

    def explain(q: np.ndarray) -> list[str]:
        robot_side = {world.robot_name, *world.attached()}
        names = []
        for c in world.checker.contacts_at(list(joints), q):
            for n in (c.body_a, c.body_b):
                if n not in robot_side and n not in names:
                    names.append(n)
        return names

    return MotionProblem(space=space, is_valid=lambda q: bool(valid(q)),
                         velocity=world.velocity_limits(list(joints)), explain=explain)


def plan_free(world: World, joints: Sequence[str], start: np.ndarray, goal: np.ndarray,
              *, seed: int, settings: PlannerSettings) -> MotionResult:
    """A collision-free motion (nothing allowed to touch beyond the world's standing
    allowances); the world's joints are left at ``start``."""
    try:
        return plan_motion(problem_for(world, joints), start, goal, seed=seed,
                           settings=settings)
    finally:
        world.set_positions(list(joints), start)


def straight(world: World, joints: Sequence[str], q0: np.ndarray, q1: np.ndarray,
             kind: str, *, step: float = 0.01) -> tuple[SegmentOut | None, list[str]]:
    """The straight joint-space segment q0 -> q1, checked densely; (segment, []) if free,
    (None, the objects hit) if not."""
    hit = world.checker.first_collision(list(joints), q0, q1, step=step)
    world.set_positions(list(joints), q1)
    if hit is not None:
        robot_side = {world.robot_name, *world.attached()}
        names = sorted({n for c in hit[1] for n in (c.body_a, c.body_b)} - robot_side)
        return None, names
    n = max(2, int(np.ceil(np.max(np.abs(q1 - q0)) / 0.05)) + 1)
    path = np.linspace(q0, q1, n)
    return segment(world, joints, path, kind), []


def segment(world: World, joints: Sequence[str], path: np.ndarray, kind: str) -> SegmentOut:
    lo, hi = world.joint_limits(list(joints))
    space = JointSpace(tuple(joints), lo, hi)
    traj = time_parameterize(space, np.asarray(path, dtype=float),
                             world.velocity_limits(list(joints)))
    return SegmentOut(kind, tuple(joints), traj.positions, traj.time_from_start)


def from_motion(result: MotionResult, kind: str) -> SegmentOut:
    traj = result.trajectory
    assert traj is not None
    return SegmentOut(kind, tuple(traj.joint_names), traj.positions, traj.time_from_start)
