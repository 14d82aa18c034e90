"""What a simulated skill implementation is given, and what it returns.

Why a protocol here and its implementation in ``tasp_cli.simulate``: skills sit below
the executor (docs/architecture.md), and a user's plugin should depend on a small,
documented surface, not on the executor's internals. A skill is a black box to the
planner; this is the robot it sees: joints, IK, a gripper, physics steps, contact
forces, and what it perceives of objects. Implementations are plain callables::

    def my_skill(ctx: SkillContext) -> SkillOutcome: ...

named ``module:callable`` in a manifest's ``implementation.sim``. Two shapes of black
box are common and get their own protocols: a :class:`Policy` (observe -> act, run by
the skill in a closed loop) and a :class:`Routine` (one opaque call: run -> outcome,
like a vendor's built-in behaviour).

Poses are ``(position (3,), quaternion xyzw (4,))`` numpy pairs in the world frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

Pose = tuple[NDArray[np.float64], NDArray[np.float64]]


class Status(StrEnum):
    """How a step (or a skill call) ended. A skill returns SUCCESS or EXECUTION_FAILURE;
    the executor's checks add the other two."""

    SUCCESS = "success"
    PRECONDITION_FAILURE = "precondition_failure"     # not in the initiation envelope
    EXECUTION_FAILURE = "execution_failure"           # the skill or a motion failed
    POSTCONDITION_FAILURE = "postcondition_failure"   # ran, but the effects are not there


@dataclass(frozen=True)
class SkillOutcome:
    """The result of one skill call; ``data`` is free-form (coverage, steps, forces)."""

    status: Status
    message: str = ""
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status is Status.SUCCESS

    @classmethod
    def success(cls, message: str = "", **data: Any) -> SkillOutcome:
        return cls(Status.SUCCESS, message, data)

    @classmethod
    def failure(cls, message: str, **data: Any) -> SkillOutcome:
        return cls(Status.EXECUTION_FAILURE, message, data)


@dataclass(frozen=True)
class Motion:
    """The result of a commanded motion: ``ok``, or why not (what it hit, where)."""

    ok: bool
    message: str = ""
    hit: tuple[str, ...] = ()


@runtime_checkable
class Policy(Protocol):
    """A closed-loop black box (a learned policy): an observation in, an action out."""

    def act(self, obs: ArrayLike) -> NDArray[np.float64]: ...


@runtime_checkable
class Routine(Protocol):
    """An opaque black box that runs to completion (a vendor's built-in behaviour)."""

    def run(self, robot: Any) -> SkillOutcome: ...


class SkillContext(Protocol):
    """The robot and world as a simulated skill sees them (implemented by
    ``tasp_cli.simulate.context.SimContext``; a real-robot executor implements its own).

    Step data: ``skill``, ``args`` (parameter -> object, e.g. ``{"door": "d1"}``),
    ``params`` (the manifest's ``implementation.params``), ``group`` (the arm the step
    uses), ``tool`` ((held object, frame) or None), ``changes`` (the skill's nominal
    effects, resolved: dicts with ``kind`` attach/detach/model/release and their
    objects), ``segment`` (the planned motion of the skill segment, possibly re-planned:
    joint names and an (N, dof) array), ``termination`` (where the envelope says the
    tool ends, resolved from where it started; None if it says nothing),
    ``termination_tol`` ((tol_xyz, tol_rpy) around it),
    ``initiation`` ((pose, tol_xyz, tol_rpy): the initiation target the step's head
    reached and the tolerances around it the skill may start anywhere within; None for
    a step without one), ``trajectory`` (the manifest's ``implementation.trajectory``
    file, if any), ``rng`` and ``state`` (per-run memory shared with classifiers)."""

    skill: str
    args: dict[str, str]
    params: dict[str, Any]
    group: str | None
    tool: tuple[str, str] | None
    changes: list[dict[str, Any]]
    segment: tuple[list[str], NDArray[np.float64]] | None
    termination: Pose | None
    termination_tol: tuple[float, float] | None
    initiation: tuple[Pose, float, float] | None
    trajectory: str | None
    rng: np.random.Generator
    state: dict[str, Any]

    # files
    def resolve_file(self, rel: str) -> Path:
        """A file named relative to the manifest, inside the bundle's inputs."""
        ...

    # robot
    def joints(self, group: str) -> list[str]: ...
    def positions(self, joints: Sequence[str]) -> NDArray[np.float64]: ...
    def tool_pose(self, group: str, tool: tuple[str, str] | None = None,
                  q: ArrayLike | None = None) -> Pose:
        """Where the tip (or held tool frame) is; with ``q``, where it would be with the
        group's joints at ``q`` (nothing moves)."""
        ...
    def ik(self, group: str, pose: Pose, *, tool: tuple[str, str] | None = None,
           seed: ArrayLike | None = None, tol_xyz: float = 0.003, tol_rpy: float = 0.03,
           free_roll: bool = False, base: ArrayLike | None = None
           ) -> NDArray[np.float64] | None:
        """Joint values of the group putting the tip (or tool frame) at ``pose``, near
        ``seed``; with ``free_roll`` the rotation about the tool's x axis is left (mostly)
        free; ``base`` solves as if the planar base stood there (x, y, yaw)."""
        ...
    def move(self, joints: Sequence[str], path: ArrayLike) -> Motion:
        """Follow a joint path kinematically, checked for collisions (the step's objects
        may be touched); held objects come along."""
        ...
    def drive(self, joints: Sequence[str], target: ArrayLike, duration: float) -> Motion:
        """Move joints to ``target`` over ``duration`` s while physics steps (contact)."""
        ...
    def collides(self, joints: Sequence[str], q: ArrayLike) -> tuple[str, ...]:
        """What the robot would hit with ``joints`` at ``q`` (the step's objects may be
        touched); nothing moves. Lets a skill choose among configurations before acting."""
        ...
    def self_collides(self, joints: Sequence[str], q: ArrayLike) -> bool:
        """Whether the robot would meet itself (another of its links, another arm) with
        ``joints`` at ``q``; nothing moves. Only the robot's own geometry and joints are
        asked, which it knows exactly, so a skill may plan with it before acting."""
        ...
    def move_tool(self, group: str, pose: Pose, *, tool: tuple[str, str] | None = None,
                  step: float = 0.01) -> Motion:
        """A straight tool motion to ``pose`` through IK (kinematic, checked)."""
        ...
    def gripper(self, group: str, close: bool) -> float:
        """Open or close the group's gripper with physics; returns the joint travel left
        to the closed (or open) value when it stopped (0: nothing in between)."""
        ...

    # objects and physics
    def object_pose(self, name: str) -> Pose:
        """Where the robot perceives the object (observation noise included)."""
        ...
    def frame_pose(self, name: str, frame: str) -> Pose: ...
    def extent(self, name: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The object's bounding box in its own frame (lower, upper corners)."""
        ...
    def grip(self, group: str, name: str, reach: float = 0.05) -> bool:
        """Close the hand on a part of an object within ``reach`` of the tip (a door's
        handle) and hold it rigidly; False if there is nothing to hold."""
        ...
    def ungrip(self, group: str) -> None: ...
    def hand_contacts(self, group: str, name: str) -> int:
        """How many distinct hand links touch the object."""
        ...
    def attach(self, name: str, group: str) -> None: ...
    def detach(self, name: str) -> None: ...
    def release_object(self, name: str) -> None:
        """Let the physics take an object that nothing holds (before a grasp)."""
        ...
    def settle(self, names: Sequence[str]) -> bool: ...
    def step(self, n: int = 1) -> None: ...
    def normal_force(self, a: str, b: str) -> float: ...
    def in_contact(self, a: str, b: str, distance: float = 0.002) -> bool: ...
    def mark_coverage(self, tool_object: str, surface: str) -> float:
        """Mark the surface cells the tool object covers now; the new coverage."""
        ...
    def coverage(self, surface: str) -> float: ...
    def apply_changes(self, kinds: Sequence[str] = ("model", "release")) -> None:
        """Apply the step's nominal effects of these kinds to the world (static models
        switched, parts released): for objects without a sim model."""
        ...
    def door_env(self, name: str, *, closed: str, open_: str) -> Any:
        """A ``DoorEnvLike`` (tasp_cli.skills.learned_policy) driving this robot;
        ``closed`` and ``open_`` name the door's static models in those roles (read them
        from the skill's model change: :func:`model_change`)."""
        ...
    def servo(self, tool: tuple[str, str] | None = None, *, free_roll: bool = False,
              posture: float = 0.0, base: bool = True, centre: bool = False) -> Any:
        """A whole-body servo (base and arm) for the step's arm: ``solve(pos, quat, seed=)``
        -> (joints, position error, rotation error), ``joints``, ``goto(pos, quat, dt)``.
        It positions ``tool`` (a held object's frame) if given; ``free_roll`` leaves the
        rotation about the tool's x axis soft; ``posture`` pulls the arm towards the
        posture it had when the servo was made (with ``centre``: towards the middle of
        the joint ranges), so the base walks instead of the arm stretching; ``base``
        False leaves the base out."""
        ...


def model_change(ctx: SkillContext, skill: str) -> dict[str, Any]:
    """The one static-model change of the step's nominal effects (``{"kind": "model",
    "object", "from", "to"}``): what an articulation skill acts on and between which
    models, read from the manifest rather than assumed from parameter or model names.
    Raises ValueError, naming ``skill``, when the envelope has none or several."""
    found = [c for c in ctx.changes if c.get("kind") == "model"]
    if len(found) != 1:
        raise ValueError(f"{skill} needs exactly one static-model change in its envelope "
                         "(changes: [{model: PARAM, from: MODEL, to: MODEL}]); it has "
                         f"{len(found)}")
    return found[0]
