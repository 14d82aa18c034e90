"""Why a step cannot be refined, as data: the exit-4 diagnosis.

Three kinds, each with the figures a user needs to fix the problem:

- ``reach``: the target is farther from the arm's first joint than the arm reaches.
  The reach is an upper bound (the sum of the distances between consecutive joint
  origins down to the tip, plus a held tool's diagonal for any grasp of it), so a
  target beyond it from every base pose the step may use is unreachable for certain
  (``definite``); refinement then stops re-sampling what cannot help (the base, the
  arm's start, the grasp) instead of retrying.
  Given: the distance, the reach, and the nearest reachable position on the way.
- ``collision``: the bodies in the way and the robot's own parts in contact.
- ``joint_limit``: the joints at a limit, with their range.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise
from typing import TYPE_CHECKING, Any

import numpy as np

from tasp_cli.manifest.model import Skill
from tasp_cli.motion import envelope as env
from tasp_cli.refine.result import StepFailure
from tasp_cli.world.scene import World
from tasp_cli.world.selfcontact import SelfContact

if TYPE_CHECKING:
    from tasp_cli.refine.cip import StepContext

#: a target this much (m) beyond the reach bound is out of reach whatever the samples
_MARGIN = 0.05
#: the grid of base poses over a base region searched for the one nearest the target
_GRID = (7, 7, 3)


def arm_reach(world: World, group: str, tool: tuple[str, str] | None = None) -> float:
    """An upper bound on how far the tip (or the held tool frame) gets from the group's
    first joint: rigid links between joint origins, whatever the joints do (prismatic
    joints add their travel)."""
    joints = world.group_joints(group)
    pts = [world.joint_origin(j) for j in joints]
    tip = world.link_pose(world.tip_link(group))[0]
    pts.append(np.asarray(tip))
    reach = float(sum(np.linalg.norm(b - a) for a, b in pairwise(pts)))
    lo, hi = world.joint_limits(joints)
    for k, j in enumerate(joints):
        if world.joint_is_prismatic(j):
            reach += float(hi[k] - lo[k])
    if tool is not None and tool[0] in world.object_names():
        # any grasp of the tool: its frame is at most the tool's diagonal from the tip
        lo, hi = world.aabb(tool[0])
        reach += float(np.linalg.norm(np.asarray(hi) - np.asarray(lo)))
    return reach


def _root(world: World, group: str) -> np.ndarray:
    return world.first_joint_position(group)


def _roots_over_region(ctx: StepContext, group: str, region: Any,
                       binding: dict[str, str]) -> list[np.ndarray]:
    """The arm's first joint at base poses on a grid over the base region, its
    boundary included (the joint's offset from the base is rigid)."""
    from tasp_cli.world.kinematics import base_grid

    w = ctx.world
    base = w.group_joints("base")
    here = w.get_positions(base)
    out = []
    try:
        for q in base_grid(w, region, binding, n=_GRID):
            w.set_positions(base, q)
            out.append(_root(w, group))
    finally:
        w.set_positions(base, here)
    return out


def reach(ctx: StepContext, goal: env.TipGoal, region: Any = None,
          binding: dict[str, str] | None = None) -> dict[str, Any]:
    """The reach diagnosis of a target: from where the arm is, and, for a step with a
    base region, from the base pose of that region nearest to it."""
    w = ctx.world
    target = np.asarray(goal.pos, dtype=float)
    key = (goal.group, goal.tool, tuple(np.round(target, 3)), id(region))
    hit = ctx.diagnoses.get(key)
    if hit is not None:
        return dict(hit)
    limit = arm_reach(w, goal.group, goal.tool)
    roots = [_root(w, goal.group)]
    if region is not None and "base" in w.groups():
        roots += _roots_over_region(ctx, goal.group, region, binding or {})
    dists = [float(np.linalg.norm(target - r)) for r in roots]
    k = int(np.argmin(dists))
    d, root = dists[k], roots[k]
    nearest = root + (target - root) / (d or 1.0) * min(d, limit)
    out = {"kind": "reach", "group": goal.group, "target": _r(target),
           "relative_to": goal.relative_to, "distance": round(d, 3),
           "reach": round(limit, 3), "from": _r(root),
           "over": "the base region" if region is not None else "the arm's base",
           "nearest_reachable": _r(nearest), "definite": d > limit + _MARGIN}
    ctx.diagnoses[key] = out
    return dict(out)


def beyond_reach(ctx: StepContext, goal: env.TipGoal) -> bool:
    """Whether the target is beyond the reach bound from the arm's first joint where it
    stands now (no configuration of the arm gets there)."""
    w = ctx.world
    d = float(np.linalg.norm(np.asarray(goal.pos, dtype=float) - _root(w, goal.group)))
    return d > arm_reach(w, goal.group, goal.tool) + _MARGIN


def out_of_reach(ctx: StepContext, skill: Skill, binding: dict[str, str],
                 goal: env.TipGoal) -> StepFailure | None:
    """A target beyond the arm's reach bound from where the arm stands fails at once
    (no IK restarts spent on it), with the reach diagnosis."""
    if not beyond_reach(ctx, goal):
        return None
    region = env.base_region(skill) if "base" in ctx.world.groups() else None
    return StepFailure("no IK solution at the initiation target (unreachable)",
                       diagnosis=reach(ctx, goal, region, binding))


def own_suffix(own: Sequence[SelfContact]) -> str:
    """The robot's own parts in collision, for a failure's reason."""
    return f": {'; '.join(c.describe() for c in own)}" if own else ""


def ik_diagnosis(ctx: StepContext, skill: Skill, binding: dict[str, str],
                 goal: env.TipGoal, res: Any) -> dict[str, Any]:
    """The diagnosis of a failed IK query of a step (its base region if it has one)."""
    region = env.base_region(skill) if "base" in ctx.world.groups() else None
    return ik_failure(ctx, goal, res, region, binding)


def ik_failure(ctx: StepContext, goal: env.TipGoal, res: Any, region: Any = None,
               binding: dict[str, str] | None = None) -> dict[str, Any]:
    """The diagnosis of a failed IK query at ``goal``."""
    from tasp_cli.world.selfcontact import self_contacts

    w = ctx.world
    if res.status.value == "collision":
        bodies = sorted(w.checker.touched(res.contacts))
        return {"kind": "collision", "bodies": bodies,
                "self": [c.describe() for c in self_contacts(w, res.contacts)]}
    out = reach(ctx, goal, region, binding)
    out["best_error"] = round(float(res.error_pos), 3)
    return out


def joint_limit(world: World, joints: list[str], q: Any, tol: float = 0.02
                ) -> dict[str, Any]:
    lo, hi = world.joint_limits(joints)
    at = [{"joint": j, "value": round(float(v), 4), "range": [round(float(a), 4),
                                                            round(float(b), 4)]}
          for j, v, a, b in zip(joints, q, lo, hi, strict=True)
          if v - a < tol or b - v < tol]
    return {"kind": "joint_limit", "joints": at}


def describe(diag: dict[str, Any]) -> str:
    """One sentence for people (the same figures as the data)."""
    kind = diag.get("kind")
    if kind == "reach":
        t = ", ".join(f"{v:g}" for v in diag["target"])
        n = ", ".join(f"{v:g}" for v in diag["nearest_reachable"])
        where = (f"the target ({t}) is {diag['distance']:.2f} m from the {diag['group']} "
                 f"group's first joint at best over {diag['over']}, which reaches at most "
                 f"{diag['reach']:.2f} m")
        if diag["definite"]:
            return f"{where}; the nearest reachable point towards it is ({n})"
        best = diag.get("best_error")
        return ("no arm configuration came within the tolerance of the target"
                + (f" (closest: {best:g} m off)" if best is not None else "") + f"; {where}")
    if kind == "collision":
        parts = list(diag.get("self", []))
        if diag.get("bodies"):
            parts.insert(0, "in collision with " + ", ".join(diag["bodies"]))
        return "; ".join(parts) if parts else "in collision"
    if kind == "joint_limit":
        return "; ".join(f"joint {j['joint']} at {j['value']:g} (range {j['range'][0]:g} "
                         f"to {j['range'][1]:g})" for j in diag["joints"])
    return ""


def _r(v: Any) -> list[float]:
    return [round(float(x), 3) for x in v]
