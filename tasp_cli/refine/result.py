"""What refining one step produces: a refinement (segments, events, targets) or a
failure that says why and what was in the way. Results carry a status, never None."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Literal

import numpy as np

from tasp_cli.world.selfcontact import SelfContact


@dataclass(frozen=True)
class SegmentOut:
    kind: str                       # head | skill | tail | navigate
    joint_names: tuple[str, ...]
    positions: np.ndarray           # (N, dof)
    times: np.ndarray               # (N,)
    velocities: np.ndarray | None = None      # (N, dof); None: at rest (a single point)
    accelerations: np.ndarray | None = None   # (N, dof)

    @property
    def length(self) -> float:
        if len(self.positions) < 2:
            return 0.0
        return float(np.sum(np.linalg.norm(np.diff(self.positions, axis=0), axis=1)))


def out_segment(kind: str, traj: Any) -> SegmentOut:
    """A timed motion-layer Trajectory as a bundle segment."""
    return SegmentOut(kind, tuple(traj.joint_names), traj.positions, traj.time_from_start,
                      traj.velocities, traj.accelerations)


@dataclass(frozen=True)
class EventOut:
    after: int
    kind: str
    object: str
    group: str | None = None
    state: str | None = None
    pose: tuple[tuple[float, ...], tuple[float, ...]] | None = None


class ChoiceKind(StrEnum):
    """The continuous choices a refined step fixes and later steps read."""

    GRASP = "grasp"          # how a held object is held (the step that attached it)
    POSE = "pose"            # where an object stands (the step that placed it)
    CONFIG = "config"        # where a joint group was left, when not a named configuration
    BASE = "base"            # where the mobile base stopped


@dataclass(frozen=True, order=True)
class Choice:
    """One continuous choice made by one plan step (0-based ``step``)."""

    kind: ChoiceKind
    subject: str             # the object (grasp, pose) or the joint group (config, base)
    step: int

    def describe(self) -> str:
        what = {ChoiceKind.GRASP: f"the grasp of {self.subject}",
                ChoiceKind.POSE: f"the placement of {self.subject}",
                ChoiceKind.CONFIG: f"the configuration of {self.subject}",
                ChoiceKind.BASE: "the base pose"}[self.kind]
        return f"{what} (step {self.step + 1})"

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind.value, "subject": self.subject, "step": self.step + 1}


@dataclass(frozen=True)
class Sampled:
    """The identity of the sample a step took: a grasp (the tip pose it asks, rounded to
    a millimetre and a milliradian-ish quaternion), a placement (the object's
    position), or a navigation's base goal (x, y, yaw). Back-jumps collect these so a
    re-sampled step takes another."""

    kind: str                        # "grasp" | "placement" | "base"
    value: tuple[float, ...]


@dataclass(frozen=True)
class TargetOut:
    """An envelope target a step was refined against, as plan.json stores it
    (bundle/format.py ``Target``): relative to its reference (``relative_to`` and its
    optional ``frame``) and resolved in the world."""

    kind: Literal["base", "tip"]
    group: str | None
    relative_to: str
    frame: str | None
    tool: tuple[str, str] | None
    xyz: tuple[float, ...]
    rpy: tuple[float, ...]
    tol_xyz: float
    tol_rpy: float
    world_xyz: tuple[float, ...]
    world_quat: tuple[float, ...]


@dataclass
class StepRefinement:
    """A refined CIP: its segments in order, the scene events between them, the targets
    it was refined against (relative and resolved), and its end configurations."""

    segments: list[SegmentOut] = field(default_factory=list)
    events: list[EventOut] = field(default_factory=list)
    targets: list[TargetOut] = field(default_factory=list)
    initiation: dict[str, float] = field(default_factory=dict)
    termination: dict[str, float] = field(default_factory=dict)
    #: objects this step placed at a sampled pose: a later step blocked by one of them
    #: back-jumps here to sample another placement
    changed: tuple[str, ...] = ()
    #: which sample of the step's choice set this refinement took (a grasp's index in
    #: the grasp set, a placement's position): a back-jump here asks for another one
    choice: Sampled | None = None
    #: a navigation that did not go to its place's nominal base pose: the place, the
    #: nominal and the used pose, why (the next step's base envelope), and what the
    #: nominal pose collides with (plan.json ``replaced_places``)
    replaced: dict[str, Any] | None = None

    @property
    def motion_length(self) -> float:
        return sum(s.length for s in self.segments)


@dataclass(frozen=True)
class StepFailure:
    """Why a step could not be refined with the samples it was given.

    ``colliders`` are the objects seen in the way (contacts of IK solutions, invalid
    starts and goals, navigation's bounding objects, sweep overlaps); ``query`` is a
    list of world AABBs around what was asked, for the blame pre-filter; ``blame_next``
    says the failure belongs to the next step (a navigation whose goal the next step's
    base envelope chose)."""

    reason: str
    colliders: tuple[str, ...] = ()
    query: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = ()
    blame_next: bool = False
    #: joint groups whose earlier configuration may be in the way (another arm, or the
    #: arm holding the tool): a back-jump may go to the step that last moved one
    groups: tuple[str, ...] = ()
    #: the failure is that every base goal collides: blame retests the goals alone
    base_goals: bool = False
    #: the initiation IK itself failed (not a later part of the CIP)
    ik_initiation: bool = False
    #: every sample ended in another arm that an earlier step put there: more samples
    #: re-draw the same collision, so the search jumps back at once (plansearch)
    other_arm: bool = False
    #: the robot's own parts (or what it holds) that collided, named
    self_contacts: tuple[SelfContact, ...] = ()
    #: set by ``Refiner.refine_plan``: the earlier continuous choices this step read
    #: (its dependencies), and whether it failed after every sample and every back-jump
    #: its budget allowed (not merely at the step-attempt cap)
    reads: tuple[Choice, ...] = ()
    exhausted: bool = False
    #: a structured why for exit 4 (reach, collision, joint limit), see refine/diagnose.py
    diagnosis: dict[str, Any] = field(default_factory=dict)
