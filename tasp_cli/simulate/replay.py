"""The plan's own picture of the world, step by step: where the plan has each object.

Why: execution-time adjustment re-plans a motion only when the world moved from what
the plan expected (an object displaced, a model in another state), and a navigation
goal moves with the object its next step works at; both compare the observed world
with this one. (Targets themselves are re-resolved from the relative form plan.json
stores with each of them: see ``Runner.goal_of``.)

The replay is a planning world built from the bundle's inputs in which the plan's
segments and scene events are applied in order, as ``tasp inspect`` does.
"""

from __future__ import annotations

from tasp_cli.bundle.format import Step
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import PoseT, as_pose


class PlanReplay:
    """A planning world that follows the plan (not the execution)."""

    def __init__(self, lp: LoadedProblem) -> None:
        self.world = World.from_problem(lp)

    def close(self) -> None:
        self.world.close()

    def reference(self, relative_to: str, frame: str | None) -> PoseT:
        return reference(self.world, relative_to, frame)

    def advance(self, step: Step) -> None:
        """Apply one step of the plan: its segments' end configurations and its events."""
        w = self.world
        for ev in step.events:
            if ev.after == -1:
                w.apply_event(ev)
        for k, seg in enumerate(step.segments):
            if seg.points:
                w.set_positions(seg.joint_names, seg.points[-1].positions)
            for ev in step.events:
                if ev.after == k:
                    w.apply_event(ev)


def reference(world: World, relative_to: str, frame: str | None) -> PoseT:
    if relative_to == "world":
        return as_pose((0.0, 0.0, 0.0))
    return world.frame_pose(relative_to, frame) if frame else world.object_pose(relative_to)
