"""A manipulation step's initiation samples: grasps (in the task plan's family, in a
random order), one envelope target, or placements on a surface nearest the arm first.

Why apart from cip.py: what is sampled and in which order is one decision with its own
reasons (a back-jump's avoided samples, a full surface); cip.py only tries them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tasp_cli.manifest.model import DetachChange, Skill
from tasp_cli.motion import envelope as env
from tasp_cli.motion.placement import placement_poses
from tasp_cli.refine.result import (
    Sampled,
)
from tasp_cli.refine.samples import avoid_radius, near_placement
from tasp_cli.refine.stepcontext import StepContext
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import compose, invert


def aabb_of(goal: env.TipGoal, r: float = 0.3) -> tuple[tuple[float, ...], tuple[float, ...]]:
    return tuple((goal.pos - r).tolist()), tuple((goal.pos + r).tolist())



def initiation_goals(ctx: StepContext, skill: Skill, binding: dict[str, str],
                     rng: np.random.Generator, avoid: frozenset[Sampled] = frozenset()
                     ) -> list[env.TipGoal]:
    """Candidate initiation targets, in the order they will be tried (none of the
    samples in ``avoid``)."""
    w, m = ctx.world, ctx.manifest
    if skill.grasps is not None:
        goals = env.grasp_goals(w, m, skill.grasps, binding)
        if ctx.grasp_only is not None:       # the family the task plan chose
            n = skill.grasps.symmetry.count
            goals = [g for i, g in enumerate(goals) if i // n in ctx.grasp_only]
        order = rng.permutation(len(goals))
        return [goals[i] for i in order]
    targets = env.tip_targets(skill.envelope.initiation.tip if skill.envelope else None)
    if targets:   # one target: each sample is another IK solution for it (keyed apart)
        return [env.resolve_tip(w, m, targets[0], binding)] * ctx.settings.samples_per_step
    detach = change_of(skill, DetachChange)
    if detach is not None and detach.onto is not None:
        obj, surface = env.ref(detach.detach, binding), env.ref(detach.onto, binding)
        spec = ctx.lp.model.objects[surface].surface
        if spec is None:
            return []
        group = w.attached().get(obj)
        if group is None:
            return []
        grasp = w.grasp_of(obj)   # object in tip frame
        n = ctx.settings.samples_per_step
        # packed toward the arm's root, nearest it first: an arm reaches near
        # placements more often than far ones, every unreachable draw costs a full IK
        # with restarts, and packed ones leave the rest of the surface in one piece
        root = w.first_joint_position(group)
        poses = placement_poses(w, surface, obj, rng, DRAWS * n,
                                region=(spec.size, spec.xyz, spec.margin),
                                rest_quat=ctx.rest.get(obj, w.object_pose(obj)[1]),
                                avoid=[w.aabb(o) for o in standing(w, obj, surface)],
                                toward=root)
        if avoid:
            radius = avoid_radius(w, obj)
            poses = [(pos, quat) for pos, quat in poses if not near_placement(
                pos, avoid, radius)]
        poses = poses[:2 * n]      # as many lattice cells as draws: a placement tries both
        approach = None
        if skill.head and skill.head.approach:
            d = np.asarray(skill.head.approach.direction, dtype=float)
            approach = tuple((d / (np.linalg.norm(d) or 1.0) * skill.head.approach.distance
                              ).tolist())
        out = []
        for pos, quat in poses:
            tip = compose((pos, quat), invert(grasp))
            out.append(env.TipGoal(group, tip[0], tip[1], 0.005, 0.05, None, surface, None,
                                   tuple(pos.tolist()), (0.0, 0.0, 0.0), approach))
        return out
    return []



#: placement draws per sample kept: the nearest of them to the arm are tried
DRAWS = 4


def standing(w: World, held: str, surface: str) -> list[str]:
    """The movable objects standing in the world (not held): placements keep clear of
    them (fixed geometry is left to the IK's exact collision check)."""
    return [o for o in w.movable_or_articulated()
            if w.is_movable(o) and o not in w.attached() and o not in (held, surface)]


def change_of(skill: Skill, kind: type) -> Any:
    for ch in (skill.envelope.changes if skill.envelope else []):
        if isinstance(ch, kind):
            return ch
    return None

