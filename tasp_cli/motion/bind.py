"""The one place where the motion layer meets a World: joint groups become spaces,
the collision checker becomes the validity callable, blame names the colliders.

Why here: planners (planner.py, navigate.py) see only callables; this module knows
the World API (tasp_cli.world.scene) and nothing else does. Every function leaves the
planned joints where they were (checks move them) and derives all randomness from
``seed``: IK restarts, OMPL's samples and the shortcutting.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.motion.grid import (
    FootprintKernels,
    OccupancyGrid,
    box_polygon,
    footprint_kernels,
    grow_polygon,
)
from tasp_cli.motion.navigate import NavSettings, navigate
from tasp_cli.motion.planner import MotionProblem, PlannerSettings, plan_motion
from tasp_cli.motion.result import MotionError, MotionResult, NavResult
from tasp_cli.motion.seeding import derive_seed
from tasp_cli.motion.space import JointSpace, concat

World = Any   # tasp_cli.world.scene.World, not imported: importing it loads PyBullet


@dataclass(frozen=True, eq=False)
class Binding:
    """Groups of one world as a motion problem (joints in group order, base first)."""

    world: World
    joints: tuple[str, ...]
    problem: MotionProblem

    @property
    def space(self) -> JointSpace:
        return self.problem.space


def scene_bounds(world: World) -> tuple[np.ndarray, np.ndarray]:
    """The x, y box of every object (not the robot): where a base may go."""
    held = set(world.attached())
    boxes = [world.aabb(n) for n in world.object_names() if n not in held]
    lo = np.min([b[0] for b in boxes], axis=0)[:2]
    hi = np.max([b[1] for b in boxes], axis=0)[:2]
    return lo, hi


def group_space(world: World, groups: Sequence[str], *,
                base_bounds: tuple[ArrayLike, ArrayLike] | None = None) -> JointSpace:
    """The product space of ``groups`` ("base" first if present: x, y within
    ``base_bounds``, default the scene's extent; yaw wraps)."""
    if not groups:
        raise MotionError("no joint group given")
    if "base" in groups[1:]:
        raise MotionError("the planar base must come first in a whole-body group list")
    parts = []
    for g in groups:
        joints = world.group_joints(g)
        if g == "base":
            lo, hi = scene_bounds(world) if base_bounds is None else base_bounds
            lo = np.array([*np.asarray(lo, float)[:2], -np.pi])
            hi = np.array([*np.asarray(hi, float)[:2], np.pi])
            parts.append(JointSpace(tuple(joints), lo, hi, "se2"))
        else:
            lo, hi = world.joint_limits(joints)
            parts.append(JointSpace(tuple(joints), lo, hi))
    return concat(parts)


def bind(world: World, groups: str | Sequence[str], *,
         base_bounds: tuple[ArrayLike, ArrayLike] | None = None) -> Binding:
    """A MotionProblem for ``groups`` of ``world``: validity is the world's checker
    (held objects follow), ``explain`` the names of what a configuration touches
    (:func:`blamed`)."""
    names = [groups] if isinstance(groups, str) else list(groups)
    return bind_space(world, group_space(world, names, base_bounds=base_bounds), blamed)


def blamed(world: World, joints: Sequence[str], q: np.ndarray) -> tuple[str, ...]:
    """What a configuration collides with, by the checker's blame: blocking movable
    objects first, then fixed ones, then the robot itself for a self-collision."""
    b = world.checker.blame(list(joints), q)
    out = [*b.blocking, *b.fixed]
    if b.self_collision:
        out.append(world.robot_name)
    return tuple(dict.fromkeys(out))


def touched(world: World, joints: Sequence[str], q: np.ndarray) -> list[str]:
    """What a configuration's contacts touch beyond the robot side, first seen first
    (cheaper than :func:`blamed`: no blame search, and no self-collision named)."""
    return world.checker.touched(world.checker.contacts_at(list(joints), q))


def bind_space(world: World, space: JointSpace,
               explain: Callable[[World, Sequence[str], np.ndarray], Sequence[str]] = touched,
               ) -> Binding:
    """A MotionProblem over ``space``'s joints of ``world`` with the world's checker as
    validity and ``explain`` naming colliders (:func:`touched` or :func:`blamed`)."""
    joints = space.names
    valid = world.checker.validity_fn(list(joints))
    problem = MotionProblem(space, valid, world.velocity_limits(list(joints)),
                            lambda q: explain(world, joints, q),
                            acceleration=world.acceleration_limits(list(joints)))
    return Binding(world, joints, problem)


def bind_joints(world: World, joints: Sequence[str]) -> Binding:
    """:func:`bind_space` over joints within their limits (an arm's, or a gripper's)."""
    lo, hi = world.joint_limits(list(joints))
    return bind_space(world, JointSpace(tuple(joints), lo, hi))


def plan_joints(world: World, groups: str | Sequence[str], goal: ArrayLike, *,
                seed: int, start: ArrayLike | None = None,
                settings: PlannerSettings | None = None) -> MotionResult:
    """Plan ``groups`` (e.g. "arm", or ["base", "arm"] for the whole body) from
    ``start`` (default: where they are) to ``goal``, one configuration or several."""
    b = bind(world, groups)
    before = world.get_positions(list(b.joints))
    try:
        q0 = before if start is None else start
        return plan_motion(b.problem, q0, goal, seed=seed, settings=settings)
    finally:
        world.set_positions(list(b.joints), before)


def ik_goals(world: World, group: str, pos: ArrayLike, quat: ArrayLike, *, seed: int,
             tol_xyz: float = 0.01, tol_rpy: float = 0.05, tool: tuple[str, str] | None = None,
             count: int = 4, tries: int = 8, restarts: int = 10,
             ) -> tuple[list[np.ndarray], tuple[str, ...]]:
    """Up to ``count`` distinct collision-free IK solutions for one tip (or tool) pose:
    a region goal. Also returns the objects the rejected solutions collided with."""
    from tasp_cli.world.kinematics import ik

    rng = np.random.default_rng(derive_seed(seed, "ik", group))
    joints = world.group_joints(group)
    lo, hi = world.joint_limits(joints)
    sols: list[np.ndarray] = []
    hit: dict[str, None] = {}
    for k in range(tries):
        start = None if k == 0 else rng.uniform(lo, hi)
        r = ik(world, group, pos, quat, tol_xyz, tol_rpy, rng, tool=tool, seed=start,
               max_restarts=restarts)
        if r.ok and r.q is not None and all(np.linalg.norm(r.q - s) > 0.05 for s in sols):
            sols.append(np.asarray(r.q, dtype=float))
            if len(sols) >= count:
                break
        for c in r.contacts:
            hit.setdefault(c.body_b, None)
    return sols, tuple(hit)


def plan_to_pose(world: World, group: str, pos: ArrayLike, quat: ArrayLike, *, seed: int,
                 tol_xyz: float = 0.01, tol_rpy: float = 0.05,
                 tool: tuple[str, str] | None = None, n_goals: int = 4,
                 start: ArrayLike | None = None,
                 settings: PlannerSettings | None = None) -> MotionResult:
    """Plan ``group`` to any configuration whose tip (or ``tool``, a held object's
    frame) is at the pose within tolerance: several IK solutions as one goal."""
    b = bind(world, group)
    before = world.get_positions(list(b.joints))
    try:
        if start is not None:
            world.set_positions(list(b.joints), start)
        goals, hit = ik_goals(world, group, pos, quat, seed=seed, tol_xyz=tol_xyz,
                              tol_rpy=tol_rpy, tool=tool, count=n_goals)
        q0 = world.get_positions(list(b.joints))
        if not goals:
            from tasp_cli.motion.result import PlanStats, PlanStatus

            why = f": the solutions collide with {', '.join(hit)}" if hit else ""
            return MotionResult(PlanStatus.INVALID_GOAL, b.joints, np.empty((0, len(b.joints))),
                                message=f"no collision-free IK solution for the pose{why}",
                                blame=hit, stats=PlanStats(seed=seed))
        return plan_motion(b.problem, q0, goals, seed=seed, settings=settings)
    finally:
        world.set_positions(list(b.joints), before)


def footprint_of(world: World) -> np.ndarray:
    """The planar base's footprint polygon (base frame), padding included."""
    base = world.problem.manifest.model.robot.base
    if base.kind != "planar":
        raise MotionError("the robot has no planar base to navigate")
    fp = base.footprint
    if fp.box is not None:
        return box_polygon(fp.box[0], fp.box[1], fp.padding)
    return grow_polygon(np.asarray(fp.polygon, dtype=float), fp.padding)


def navigate_base(world: World, goal: ArrayLike, *, seed: int, start: ArrayLike | None = None,
                  grid: OccupancyGrid | None = None, resolution: float = 0.05,
                  headings: int = 16, kernels: FootprintKernels | None = None,
                  method: str = "lattice", settings: NavSettings | None = None,
                  ompl_settings: PlannerSettings | None = None) -> NavResult:
    """Drive the planar base to ``goal`` (x, y, yaw, or several). ``grid`` defaults to
    the world's geometry in the robot's height band (or pass a ROS map, mapfile.py).
    ``method="ompl"`` plans in SE2 with OMPL instead, with the exact check only."""
    from tasp_cli.motion.occupancy import world_occupancy

    if method not in ("lattice", "ompl"):
        raise MotionError(f"unknown navigation method '{method}': lattice or ompl")
    joints = world.group_joints("base")
    before = world.get_positions(joints)
    try:
        q0 = before if start is None else np.asarray(start, dtype=float)
        if grid is None:
            grid = world_occupancy(world, resolution=resolution)
        lo = np.array(grid.origin)
        hi = lo + np.array(grid.shape) * grid.resolution
        b = bind(world, "base", base_bounds=(lo, hi))
        if method == "ompl":
            r = plan_motion(b.problem, q0, goal, seed=seed, settings=ompl_settings)
            return NavResult(r.status, r.joint_names, r.path, r.trajectory, r.message,
                             r.blame, r.stats)
        fk = kernels or footprint_kernels(footprint_of(world), grid.resolution, headings)
        return navigate(grid, fk, b.space, q0, goal, is_valid=b.problem.is_valid,
                        velocity=b.problem.velocity, acceleration=b.problem.acceleration,
                        seed=seed, explain=b.problem.explain,
                        candidates=set(world.movable_or_articulated()), settings=settings)
    finally:
        world.set_positions(joints, before)
