"""A skill's nominal effects, where the simulation has no finer model of them.

An articulated object with a ``sim_model`` changes state only through its joint (the
skill must move it; the checks read the joint). One without a sim model (the drawer of
``c1``, the jar's lid) has only its static models, so the playback skill switches them
at the end, as the planner's nominal effect says; objects resting in it move along.

A released part (``release: lid, to: {...}``) is the one place the simulation takes a
shortcut: the manifest says where the part goes, not how; it appears as a free body at
the release pose's x and y, set down on whatever is below (found by a ray), and falls
and settles by physics. It exists only in the physics world, which checks the robot
against it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from tasp_cli.simulate.coverage import shape_corners
from tasp_cli.world.transforms import compose, pose_from

if TYPE_CHECKING:
    from tasp_cli.simulate.context import SimContext

#: Mass of a released part, kg (parts declare no mass).
PART_MASS = 0.02


def apply_change(ctx: SimContext, ch: dict[str, Any]) -> None:
    sim = ctx.sim
    if ch["kind"] == "model":
        obj = sim.objects[ch["object"]]
        if obj.mode == "articulated":
            return
        sim.set_model(ch["object"], ch["to"])
        for w in (ctx.run.mirror, ctx.run.belief):
            w.set_model(ch["object"], ch["to"])
    elif ch["kind"] == "release":
        release_part(ctx, ch)


def release_part(ctx: SimContext, ch: dict[str, Any]) -> str:
    sim = ctx.sim
    spec = sim.problem.model.objects[ch["object"]]
    part = spec.parts[ch["part"]]
    to = ch["to"]
    ref = sim.object_pose(to["relative_to"]) if to["relative_to"] != "world" else (
        np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    pose = compose(ref, pose_from(to["xyz"], to["rpy"]))
    corners = np.vstack([shape_corners(s) for s in part.shapes])
    bottom = float(-corners[:, 2].min())
    z = ctx.sim.surface_below(pose[0])
    pos = np.array([pose[0][0], pose[0][1], z + bottom + 0.002])
    name = f"{ch['object']}.{ch['part']}"
    sim.add_part(name, part.shapes, PART_MASS, (pos, pose[1]))
    for _ in range(2 * 240):
        sim.step(1)
        if sim.speed(name) < 0.005:
            break
    ctx.run.sim_time += 1.0
    return name
