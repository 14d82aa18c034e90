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

from tasp_cli.motion.bind import bind_joints
from tasp_cli.motion.planner import PlannerSettings, plan_motion
from tasp_cli.motion.result import MotionResult
from tasp_cli.motion.space import JointSpace
from tasp_cli.motion.timing import time_parameterize
from tasp_cli.refine.result import SegmentOut, out_segment
from tasp_cli.world.scene import World


def allowing(world: World, pairs: Iterable[tuple[str, str]]) -> Any:
    pairs = list(pairs)
    return world.checker.allowed(pairs) if pairs else nullcontext()


def plan_free(world: World, joints: Sequence[str], start: np.ndarray, goal: np.ndarray,
              *, seed: int, settings: PlannerSettings) -> MotionResult:
    """A collision-free motion (nothing allowed to touch beyond the world's standing
    allowances); the world's joints are left at ``start``."""
    try:
        return plan_motion(bind_joints(world, joints).problem, start, goal, seed=seed,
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
        return None, sorted(world.checker.touched(hit[1]))
    n = max(2, int(np.ceil(np.max(np.abs(q1 - q0)) / 0.05)) + 1)
    path = np.linspace(q0, q1, n)
    return segment(world, joints, path, kind), []


def segment(world: World, joints: Sequence[str], path: np.ndarray, kind: str) -> SegmentOut:
    lo, hi = world.joint_limits(list(joints))
    space = JointSpace(tuple(joints), lo, hi)
    traj = time_parameterize(space, np.asarray(path, dtype=float),
                             world.velocity_limits(list(joints)),
                             amax=world.acceleration_limits(list(joints)))
    return out_segment(kind, traj)


def from_motion(result: MotionResult, kind: str) -> SegmentOut:
    traj = result.trajectory
    assert traj is not None
    return out_segment(kind, traj)


def cartesian(world: World, group: str, q0: np.ndarray, pose0: Any, pose1: Any, kind: str,
              *, tool: tuple[str, str] | None, rng: np.random.Generator,
              step: float = 0.01, tol_xyz: float = 0.003, tol_rpy: float = 0.03
              ) -> tuple[SegmentOut | None, list[str], np.ndarray | None]:
    """Follow the straight line (and slerp) from pose0 to pose1 with the tip or tool,
    IK seeded from the previous waypoint (so the arm does not swing between solutions).
    Returns (segment, [], final q) or (None, objects hit or [], None)."""
    from tasp_cli.world.kinematics import ik
    from tasp_cli.world.transforms import slerp

    joints = world.group_joints(group)
    dist = float(np.linalg.norm(np.asarray(pose1[0]) - np.asarray(pose0[0])))
    ang = float(np.arccos(min(1.0, abs(float(np.dot(pose0[1], pose1[1]))))) * 2)
    n = max(2, int(np.ceil(max(dist / step, ang / 0.05))))
    q = np.asarray(q0, dtype=float)
    path = [q]
    for k in range(1, n + 1):
        t = k / n
        pos = (1 - t) * np.asarray(pose0[0]) + t * np.asarray(pose1[0])
        quat = slerp(np.asarray(pose0[1]), np.asarray(pose1[1]), t)
        # Seeded from the previous waypoint. (Seeding one waypoint ahead, 2q - q_prev,
        # saved IK iterations, but with it packed_blocks seed 2 failed: every round's
        # Pick retreat then hit the table, likely because a seed already within the
        # tolerance is accepted as it is. Reverted.)
        res = ik(world, group, pos, quat, tol_xyz, tol_rpy, rng, tool=tool, max_restarts=1,
                 seed=q)
        if not res.ok:
            return None, sorted(world.checker.touched(res.contacts)), None
        if np.max(np.abs(res.q - q)) > 0.35:      # a jump: the arm would swing
            return None, [], None
        q = res.q
        path.append(q)
    arr = np.array(path)
    hit = world.checker.first_collision(joints, arr[0], arr[-1], step=0.02) \
        if len(arr) == 2 else None
    if hit is not None:
        return None, sorted(world.checker.touched(hit[1])), None
    world.set_positions(joints, q)
    return segment(world, joints, arr, kind), [], q
