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
from tasp_cli.motion.bind import bind_space
from tasp_cli.motion.grid import footprint_kernels
from tasp_cli.motion.navigate import navigate
from tasp_cli.motion.occupancy import world_occupancy
from tasp_cli.motion.seeding import stream, sub_seed
from tasp_cli.motion.space import JointSpace
from tasp_cli.refine.cip import StepContext
from tasp_cli.refine.result import Sampled, StepFailure, StepRefinement, TargetOut, out_segment
from tasp_cli.world.kinematics import sample_base

#: navigation lattice: cell size (m) and headings
RESOLUTION = 0.05
HEADINGS = 16
#: how far (m) the first navigation grid reaches beyond the start and the goals
WINDOW_MARGIN = 2.0
#: at most this many batches of base goals are drawn from a region (``_more_if_crowded``)
GOAL_BATCHES = 8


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
        goals = [sample_base(ctx.world, region, rng, binding) for _ in range(n)]
        return _more_if_crowded(ctx, goals, region, rng, binding), True
    place = ctx.lp.model.places.get(to)
    if place is None or place.base is None:
        return [], False
    return [np.asarray(place.base, dtype=float)], False


def _more_if_crowded(ctx: StepContext, goals: list[np.ndarray], region: Any,
                     rng: np.random.Generator, binding: Any) -> list[np.ndarray]:
    """``goals`` and, while fewer than a step's samples of them are free, further draws
    of the same size, up to GOAL_BATCHES in all.

    Why: where little of a region is free (a long body in front of a table, an annulus
    around a crowded object) the first draws may leave no goal or one, and each goal
    the next step then finds out of reach costs a back-jump and a walk; drawing more is
    a few collision checks. The first batch is the same draws as ever, so a region with
    room enough is sampled as before."""
    w = ctx.world
    base = w.group_joints("base")
    start = w.get_positions(base)
    valid = w.checker.validity_fn(base)
    want, n = ctx.settings.samples_per_step, len(goals)
    try:
        free = sum(1 for g in goals if valid(g))
        for _ in range(GOAL_BATCHES - 1):
            if free >= want:
                break
            more = [sample_base(w, region, rng, binding) for _ in range(n)]
            free += sum(1 for g in more if valid(g))
            goals += more
    finally:
        w.set_positions(base, start)
    return goals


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


def _goals_collide(ctx: StepContext, to: str, goals: Sequence[Any], from_next: bool,
                   start: Any) -> StepFailure:
    """Every base goal collides: what they touch, and a query box around them."""
    w = ctx.world
    base = w.group_joints("base")
    colliders = w.checker.touched(c for g in goals[:8] for c in w.checker.contacts_at(base, g))
    w.set_positions(base, start)
    lo = np.min([g[:2] for g in goals], axis=0) - 0.6
    hi = np.max([g[:2] for g in goals], axis=0) + 0.6
    query = ((float(lo[0]), float(lo[1]), 0.0), (float(hi[0]), float(hi[1]), 2.0))
    return StepFailure("every base pose of the envelope collides" if from_next else
                       f"the base pose of place '{to}' collides", tuple(colliders),
                       (query,), blame_next=from_next, base_goals=True)


def _walk(ctx: StepContext, start: Any, goals: Any, key: tuple[Any, ...]) -> Any:
    """The base's path to the nearest reachable of ``goals`` on the lattice.

    First on the part of the world around the start and the goals (a path found there
    is a path; the grid and its cost stay those of the neighbourhood however large the
    world is); only when that fails, on the whole world, which also gives the definite
    "no path" and the objects that close it."""
    w = ctx.world
    base = w.group_joints("base")
    manifest = ctx.manifest
    assert isinstance(manifest.robot.base, PlanarBase)
    fk = footprint_kernels(footprint_polygon(manifest.robot.base), RESOLUTION, HEADINGS)
    lo, hi = w.joint_limits(base)
    bound = bind_space(w, JointSpace(tuple(base), lo, hi, kind="se2"))
    pts = np.vstack([start[None, :2], goals[:, :2]])
    window = (pts.min(axis=0) - WINDOW_MARGIN, pts.max(axis=0) + WINDOW_MARGIN)
    res = None
    for win in (window, None):
        grid = world_occupancy(w, resolution=RESOLUTION, window=win)
        res = navigate(grid, fk, bound.space, start, goals,
                       is_valid=bound.problem.is_valid, velocity=bound.problem.velocity,
                       acceleration=bound.problem.acceleration,
                       seed=sub_seed(ctx.settings.seed, *key, "nav"),
                       explain=bound.problem.explain,
                       candidates=w.movable_or_articulated())
        w.set_positions(base, start)
        if res.solved:
            break
    assert res is not None
    return res


def refine_navigation(ctx: StepContext, to: str, next_skill: Skill | None,
                      next_args: Sequence[str] | None, key: tuple[Any, ...],
                      avoid: frozenset[Sampled] = frozenset()
                      ) -> StepRefinement | StepFailure:
    """Walk to a goal of the place (``avoid``: base goals an earlier refinement of this
    step took, which a back-jump here asks to leave)."""
    w = ctx.world
    base = w.group_joints("base")
    start = w.get_positions(base)
    goals, from_next = goal_candidates(ctx, to, next_skill, next_args, key)
    if not goals:
        return StepFailure(f"place '{to}' has no base pose and the next step has no base "
                           "envelope: nowhere to go")
    valid = w.checker.validity_fn(base)
    free = [g for g in goals if valid(g)]
    if from_next and avoid:
        radius = avoid_base_radius(ctx.manifest.robot.base)
        free = [g for g in free if not near_base(g, avoid, radius)] or free
    if not free:
        return _goals_collide(ctx, to, goals, from_next, start)
    w.set_positions(base, start)
    res = _walk(ctx, start, np.array(free[: ctx.settings.samples_per_step]), key)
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
        targets=[TargetOut("base", None, "world", None, None,
                           (float(end[0]), float(end[1]), 0.0), (0.0, 0.0, float(yaw)), 0.0, 0.0,
                           (float(end[0]), float(end[1]), 0.0),
                           (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)))],
        initiation=dict(zip(base, map(float, start), strict=True)),
        termination=dict(zip(base, map(float, end), strict=True)), replaced=replaced,
        choice=Sampled("base", tuple(round(float(v), 3) for v in end)) if from_next else None)


def avoid_base_radius(base: Any) -> float:
    """Base goals closer than this to an avoided one count as the same choice: half the
    footprint's shorter side (a re-sampled walk must stand somewhere else)."""
    pts = footprint_polygon(base)
    return 0.5 * float(min(np.ptp(pts[:, 0]), np.ptp(pts[:, 1])))


def near_base(goal: np.ndarray, avoid: frozenset[Sampled], radius: float) -> bool:
    return any(a.kind == "base" and math.hypot(a.value[0] - float(goal[0]),
                                               a.value[1] - float(goal[1])) < radius
               for a in avoid)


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
        hits = w.checker.touched(w.checker.contacts_at(base, nominal))
    w.set_positions(base, here)
    skill = next(n for n, s in ctx.manifest.skills.items() if s is next_skill)
    return {"place": to, "nominal": [round(float(v), 6) for v in nominal],
            "used": [round(float(v), 6) for v in end], "by": skill,
            "nominal_collides": sorted(hits)}
