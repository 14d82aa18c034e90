"""What refining one step produces: a refinement (segments, events, targets) or a
failure that says why and what was in the way. Results carry a status, never None."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class SegmentOut:
    kind: str                       # head | skill | tail | navigate
    joint_names: tuple[str, ...]
    positions: np.ndarray           # (N, dof)
    times: np.ndarray               # (N,)

    @property
    def length(self) -> float:
        if len(self.positions) < 2:
            return 0.0
        return float(np.sum(np.linalg.norm(np.diff(self.positions, axis=0), axis=1)))


@dataclass(frozen=True)
class EventOut:
    after: int
    kind: str
    object: str
    group: str | None = None
    state: str | None = None
    pose: tuple[tuple[float, ...], tuple[float, ...]] | None = None


@dataclass
class StepRefinement:
    """A refined CIP: its segments in order, the scene events between them, the targets
    it was refined against (relative and resolved), and its end configurations."""

    segments: list[SegmentOut] = field(default_factory=list)
    events: list[EventOut] = field(default_factory=list)
    targets: list[dict[str, Any]] = field(default_factory=list)
    initiation: dict[str, float] = field(default_factory=dict)
    termination: dict[str, float] = field(default_factory=dict)
    #: objects this step placed at a sampled pose: a later step blocked by one of them
    #: back-jumps here to sample another placement
    changed: tuple[str, ...] = ()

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
    detail: dict[str, Any] = field(default_factory=dict)
