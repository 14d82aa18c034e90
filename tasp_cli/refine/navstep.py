"""Refine a navigation step (GoTo): choose the base goal, plan the base, move it.

Why the goal comes from the *next* step: a place is a symbol; where exactly the base
must stand is decided by what the robot does there. If the next skill's envelope has
a base region (Erase: 0.75-0.95 m in front of the board, facing it), the goal is
sampled there; otherwise it is the place's nominal base pose. When no sampled goal
is free, the failure belongs to the next skill (``blame_next``): the open door does
not block the walk, it blocks erasing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from tasp_cli.manifest.model import PlanarBase, Skill
from tasp_cli.motion import envelope as env
from tasp_cli.motion.grid import footprint_kernels
from tasp_cli.motion.navigate import navigate
from tasp_cli.motion.occupancy import world_occupancy
from tasp_cli.motion.space import JointSpace
from tasp_cli.refine.cip import StepContext
from tasp_cli.refine.result import StepFailure, StepRefinement, out_segment
from tasp_cli.refine.seeding import stream, sub_seed
from tasp_cli.world.kinematics import sample_base

#: navigation lattice: cell size (m) and headings
RESOLUTION = 0.05
HEADINGS = 16
#: how far (m) the first navigation grid reaches beyond the start and the goals
WINDOW_MARGIN = 2.0


def footprint_polygon(base: PlanarBase) -> np.ndarray:
    fp = base.footprint
    if fp.box is not None:
        hx, hy = fp.box[0] / 2 + fp.padding, fp.box[1] / 2 + fp.padding
        return np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    pts = np.asarray(fp.polygon, dtype=float)
    if fp.padding:
        c = pts.mean(axis=0)
        d = pts - c
        n = np.linalg.norm(d, axis=1, keepdims=True)
        pts = pts + d / np.where(n == 0, 1, n) * fp.padding
    return pts


def goal_candidates(ctx: StepContext, to: str, next_skill: Skill | None,
                    next_args: Sequence[str] | None, key: tuple[Any, ...]
                    ) -> tuple[list[np.ndarray], bool]:
    """Base goals to try, and whether they came from the next step's envelope."""
    region = env.base_region(next_skill) if next_skill is not None else None
    if region is not None and next_args is not None:
        binding = env.bind(next_skill, next_args)  # type: ignore[arg-type]
        rng = stream(ctx.settings.seed, *key, "base")
        n = max(4 * ctx.settings.samples_per_step, 12)
        return [sample_base(ctx.world, region, rng, binding) for _ in range(n)], True
    place = ctx.lp.model.places.get(to)
    if place is None or place.base is None:
        return [], False
    return [np.asarray(place.base, dtype=float)], False


def any_free_goal(ctx: StepContext, to: str, next_skill: Skill | None,
                  next_args: Sequence[str] | None, key: tuple[Any, ...]) -> bool:
    """The query a base-goal failure is about, alone: is any candidate goal free?
    (Blame asks it with one object changed; the walk there is another question.)"""
    w = ctx.world
    base = w.group_joints("base")
    start = w.get_positions(base)
    goals, _ = goal_candidates(ctx, to, next_skill, next_args, key)
    valid = w.checker.validity_fn(base)
    try:
        return any(valid(g) for g in goals)
    finally:
        w.set_positions(base, start)


def refine_navigation(ctx: StepContext, to: str, next_skill: Skill | None,
                      next_args: Sequence[str] | None, key: tuple[Any, ...]
                      ) -> StepRefinement | StepFailure:
    w = ctx.world
    base = w.group_joints("base")
    start = w.get_positions(base)
    goals, from_next = goal_candidates(ctx, to, next_skill, next_args, key)
    if not goals:
        return StepFailure(f"place '{to}' has no base pose and the next step has no base "
                           "envelope: nowhere to go")
    valid = w.checker.validity_fn(base)
    free = [g for g in goals if valid(g)]
    if not free:
        colliders: list[str] = []
        for g in goals[:8]:
            for c in w.checker.contacts_at(base, g):
                for n in (c.body_a, c.body_b):
                    if n not in (w.robot_name, *w.attached()) and n not in colliders:
                        colliders.append(n)
        w.set_positions(base, start)
        lo = np.min([g[:2] for g in goals], axis=0) - 0.6
        hi = np.max([g[:2] for g in goals], axis=0) + 0.6
        query = ((float(lo[0]), float(lo[1]), 0.0), (float(hi[0]), float(hi[1]), 2.0))
        return StepFailure("every base pose of the envelope collides" if from_next else
                           f"the base pose of place '{to}' collides", tuple(colliders),
                           (query,), blame_next=from_next, detail={"query": "base_goals"})
    w.set_positions(base, start)
    manifest = ctx.manifest
    assert isinstance(manifest.robot.base, PlanarBase)
    fk = footprint_kernels(footprint_polygon(manifest.robot.base), RESOLUTION, HEADINGS)
    lo, hi = w.joint_limits(base)
    space = JointSpace(tuple(base), lo, hi, kind="se2")

    def explain(q: np.ndarray) -> list[str]:
        out: list[str] = []
        for c in w.checker.contacts_at(base, q):
            for n in (c.body_a, c.body_b):
                if n not in (w.robot_name, *w.attached()) and n not in out:
                    out.append(n)
        return out

    goals_now = np.array(free[: ctx.settings.samples_per_step])
    # First on the part of the world around the start and the goals (a path found there
    # is a path; the grid and its cost stay those of the neighbourhood however large
    # the world is); only when that fails, on the whole world, which also gives the
    # definite "no path" and the objects that close it.
    pts = np.vstack([start[None, :2], goals_now[:, :2]])
    window = (pts.min(axis=0) - WINDOW_MARGIN, pts.max(axis=0) + WINDOW_MARGIN)
    res = None
    for win in (window, None):
        grid = world_occupancy(w, resolution=RESOLUTION, window=win)
        res = navigate(grid, fk, space, start, goals_now,
                       is_valid=lambda q: bool(valid(q)), velocity=w.velocity_limits(base),
                       acceleration=w.acceleration_limits(base),
                       seed=sub_seed(ctx.settings.seed, *key, "nav"), explain=explain,
                       candidates=w.movable_or_articulated())
        w.set_positions(base, start)
        if res.solved:
            break
    assert res is not None
    if not res.solved:
        blocked = tuple(res.blame) or tuple(getattr(res, "bounding", ()))
        g = free[0]
        lo2 = (float(min(start[0], g[0])) - 1.0, float(min(start[1], g[1])) - 1.0, 0.0)
        hi2 = (float(max(start[0], g[0])) + 1.0, float(max(start[1], g[1])) + 1.0, 2.0)
        return StepFailure(f"no path for the base ({res.status.value}): {res.message}",
                           blocked, ((lo2, hi2),))
    traj = res.trajectory
    assert traj is not None
    replaced = _replaced(ctx, to, next_skill, res.path[-1], valid) if from_next else None
    seg = out_segment("navigate", traj)
    end = res.path[-1]
    w.set_positions(base, end)
    yaw = math.atan2(math.sin(end[2]), math.cos(end[2]))
    return StepRefinement(
        segments=[seg],
        targets=[{"kind": "base", "group": None, "relative_to": "world", "frame": None,
                  "tool": None, "xyz": [float(end[0]), float(end[1]), 0.0],
                  "rpy": [0.0, 0.0, float(yaw)], "tol_xyz": 0.0, "tol_rpy": 0.0,
                  "world_xyz": [float(end[0]), float(end[1]), 0.0],
                  "world_quat": [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]}],
        initiation=dict(zip(base, map(float, start), strict=True)),
        termination=dict(zip(base, map(float, end), strict=True)), replaced=replaced)


def _replaced(ctx: StepContext, to: str, next_skill: Skill | None, end: np.ndarray,
              valid: Any) -> dict[str, Any] | None:
    """The record of a nominal base pose not used (the next step's base envelope chose
    the pose), with what the nominal pose collides with, if anything."""
    place = ctx.lp.model.places.get(to)
    if place is None or place.base is None or next_skill is None:
        return None
    w = ctx.world
    base = w.group_joints("base")
    here = w.get_positions(base)
    nominal = np.asarray(place.base, dtype=float)
    hits: list[str] = []
    if not valid(nominal):
        for c in w.checker.contacts_at(base, nominal):
            if c.body_b not in (w.robot_name, *w.attached()) and c.body_b not in hits:
                hits.append(c.body_b)
    w.set_positions(base, here)
    skill = next(n for n, s in ctx.manifest.skills.items() if s is next_skill)
    return {"place": to, "nominal": [round(float(v), 6) for v in nominal],
            "used": [round(float(v), 6) for v in end], "by": skill,
            "nominal_collides": sorted(hits)}
