"""The identity of a step's sample, so a re-sampled step takes another one.

Why: a back-jump to a step means "the choice it made does not work for a later
step". Drawing again may well produce the same grasp (a grasp set is finite) or a
placement a few millimetres from the last one (placements are tried nearest the arm
first), and the later step fails again. So each refinement records which sample it
took, and the step re-sampled after a back-jump skips the ones already taken.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tasp_cli.manifest.model import DetachChange, Skill
from tasp_cli.motion import envelope as env
from tasp_cli.refine.result import Sampled
from tasp_cli.world.scene import World


def sampled(skill: Skill, goal: env.TipGoal) -> Sampled | None:
    """The identity of a grasp or placement sample (None for a tip target, whose
    samples are IK solutions of one target)."""
    if skill.grasps is not None:
        return Sampled("grasp", tuple(round(float(v), 3) for v in (*goal.pos, *goal.quat)))
    detach = next((c for c in (skill.envelope.changes if skill.envelope else [])
                   if isinstance(c, DetachChange)), None)
    if detach is not None and detach.onto is not None and not env.tip_targets(
            skill.envelope.initiation.tip if skill.envelope else None):
        # placements: the goal's xyz is the object's sampled world position
        return Sampled("placement", tuple(round(float(v), 4) for v in goal.xyz))
    return None


def avoid_radius(w: World, obj: str) -> float:
    """Placements closer than this to an avoided one count as the same choice: half
    the object's footprint (a re-sampled placement must leave the old spot)."""
    lo, hi = w.aabb(obj)
    return 0.5 * float(max(hi[0] - lo[0], hi[1] - lo[1]))


def near_placement(pos: Any, avoid: frozenset[Sampled], radius: float) -> bool:
    p = np.asarray(pos, dtype=float)[:2]
    return any(a.kind == "placement" and float(np.linalg.norm(np.asarray(a.value[:2]) - p))
               < radius for a in avoid)
