"""The plan's own picture of the world, step by step: what its targets were resolved in.

Why: a bundle stores each envelope target relative to its reference object *and* in
the world frame. Execution-time adjustment needs, for each target, the transform from
its reference (an object, or a named frame of one in its current static model) to
the target as planned. Taking it from the two stored forms would trust the relative
form; taking it here, from the reference's planned pose when the step was refined,
is exact for every kind of target (a symmetric grasp alternative, a placement on a
surface) and equal to the stored relative form where that one is complete.

The replay is a planning world built from the bundle's inputs in which the plan's
segments and scene events are applied in order, as ``tasp inspect`` does.
"""

from __future__ import annotations

import numpy as np

from tasp_cli.bundle.format import SceneEvent, Step, Target
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import PoseT, as_pose, compose, invert


class PlanReplay:
    """A planning world that follows the plan (not the execution)."""

    def __init__(self, lp: LoadedProblem) -> None:
        self.world = World.from_problem(lp)

    def close(self) -> None:
        self.world.close()

    def reference(self, relative_to: str, frame: str | None) -> PoseT:
        return reference(self.world, relative_to, frame)

    def relative(self, target: Target) -> PoseT:
        """The target in its reference's frame, as planned (at the current replay step)."""
        goal = as_pose(target.world_xyz, target.world_quat)
        if target.relative_to == "world":
            return goal
        return compose(invert(self.reference(target.relative_to, target.frame)), goal)

    def advance(self, step: Step) -> None:
        """Apply one step of the plan: its segments' end configurations and its events."""
        w = self.world
        for ev in step.events:
            if ev.after == -1:
                apply_event(w, ev)
        for k, seg in enumerate(step.segments):
            if seg.points:
                w.set_positions(seg.joint_names, seg.points[-1].positions)
            for ev in step.events:
                if ev.after == k:
                    apply_event(w, ev)


def reference(world: World, relative_to: str, frame: str | None) -> PoseT:
    if relative_to == "world":
        return as_pose((0.0, 0.0, 0.0))
    return world.frame_pose(relative_to, frame) if frame else world.object_pose(relative_to)


def apply_event(w: World, ev: SceneEvent) -> None:
    """A scene event in a planning world (a released part has no body there)."""
    if ev.kind == "model" and ev.state:
        w.set_model(ev.object, ev.state)
    elif ev.kind == "attach" and ev.group:
        if ev.object not in w.attached():
            w.attach(ev.object, ev.group)
    elif ev.kind == "detach":
        if ev.object in w.attached():
            w.detach(ev.object)
        if ev.pose_xyz and ev.pose_quat:
            w.set_object_pose(ev.object, np.asarray(ev.pose_xyz), np.asarray(ev.pose_quat))
