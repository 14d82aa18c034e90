"""What refining one step may read: the world, the problem, the settings, and the
memory a run keeps between steps (resting orientations, the chosen grasp family,
reach diagnoses). Shared by the manipulation (cip.py) and navigation (navstep.py)
refiners."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.motion.planner import PlannerSettings
from tasp_cli.refine.settings import RefineSettings
from tasp_cli.world.scene import World


@dataclass
class StepContext:
    world: World
    lp: LoadedProblem
    settings: RefineSettings
    #: Refinement plans at three times the default step and re-validates every path at
    #: half the default (a few hundredths of a degree for the arms here; tests re-check
    #: ten times finer still): the fine check, not the search, is what must be dense, and
    #: a search at the fine step cost more than the rest of refinement (measured).
    planner: PlannerSettings = field(default_factory=lambda: PlannerSettings(
        step_scale=3.0, validate_factor=6))
    #: each movable object's orientation when it last rested (placements keep it upright)
    rest: dict[str, Any] = field(default_factory=dict)
    #: the grasp poses (indices in the skill's grasp set) the step being refined may
    #: use: the family its task-level grasp symbol names (None: every pose)
    grasp_only: tuple[int, ...] | None = None
    #: reach diagnoses already computed (refine/diagnose.py), by target
    diagnoses: dict[Any, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        from dataclasses import replace

        self.planner = replace(self.planner, max_iterations=self.settings.motion_iterations)
        for name in self.world.movable_or_articulated():
            if self.world.is_movable(name) and name not in self.world.attached():
                self.rest[name] = self.world.object_pose(name)[1]

    @property
    def manifest(self) -> Any:
        return self.lp.manifest.model

