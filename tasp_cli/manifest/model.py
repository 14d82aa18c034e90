"""The manifest: a robot and its inventory of black-box skills.

One source of truth: these models validate the YAML, generate the JSON Schema in
docs/, and are checked against the language reference docs/manifest.md by a test.
A skill is a parameterized option (initiation, termination, policy) that the
planner cannot see inside; its kinematic envelope is all the geometry it gets.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Discriminator, Field, Tag, model_validator

from tasp_cli.manifest.common import (
    EntryPoint,
    Ident,
    NonNegative,
    Positive,
    Range,
    Ref,
    RelPath,
    SkillName,
    Strict,
    Vec2,
    Vec3,
    rule,
)
from tasp_cli.manifest.literals import LiteralExpr

# --------------------------------------------------------------------------- robot


class Footprint(Strict):
    """The base's outline on the floor, in the base frame: a ``box: [length, width]``
    centred on the base origin, or a ``polygon`` of [x, y] vertices."""

    box: Vec2 | None = None
    polygon: list[Vec2] | None = Field(default=None, min_length=3)
    padding: NonNegative = Field(default=0.0, description="grown into every side for navigation")

    @model_validator(mode="after")
    def _one(self) -> Footprint:
        if (self.box is None) == (self.polygon is None):
            raise rule("a footprint needs exactly one of 'box' or 'polygon'",
                       None if self.box is None else "polygon")
        return self


class PlanarBase(Strict):
    """A mobile base moving in the plane through three virtual URDF joints (x, y, yaw)."""

    kind: Literal["planar"]
    joints: tuple[str, str, str] = Field(description="the URDF joints for x, y and yaw, in order")
    footprint: Footprint


class FixedBase(Strict):
    """A base bolted to the world at the problem's robot pose (default: the origin)."""

    kind: Literal["fixed"]


Base = Annotated[PlanarBase | FixedBase, Field(discriminator="kind")]


class Gripper(Strict):
    """Gripper joints with their open and closed values (same order as ``joints``)."""

    joints: list[str] = Field(min_length=1)
    open: list[float]
    closed: list[float]

    @model_validator(mode="after")
    def _lengths(self) -> Gripper:
        for key in ("open", "closed"):
            if len(getattr(self, key)) != len(self.joints):
                n = len(self.joints)
                raise rule(f"gripper '{key}' needs {n} value{'s' if n != 1 else ''}, one per "
                           f"gripper joint, got {len(getattr(self, key))}", key)
        return self


class Group(Strict):
    """A joint group (an arm): its joints, the tip link that skills position, a gripper.

    ``type`` makes the group a task-level object of that type, so a skill can take
    a hand as a parameter (``Grasp(?obj, ?hand)`` on a bimanual robot)."""

    joints: list[str] = Field(min_length=1)
    tip: str | None = Field(default=None, description="URDF link positioned by envelopes")
    gripper: Gripper | None = None
    type: Ident | None = None


class Robot(Strict):
    name: Ident
    urdf: RelPath = Field(description="URDF file, relative to the manifest")
    base: Base
    groups: dict[Ident, Group] = Field(min_length=1)
    configurations: dict[Ident, dict[Ident, list[float]]] = Field(
        default_factory=dict, description="named configurations: group -> joint values")
    allowed_contacts: list[tuple[str, str]] = Field(
        default_factory=list, description="URDF link pairs allowed to touch (self-contacts)")
    padding: NonNegative = Field(default=0.0, description="collision padding of the robot, m")


# ---------------------------------------------------------------------- predicates

PredicateKind = Literal["symbolic", "derived", "classifier"]
Relation = Literal["on", "in", "in_room", "near"]


class PredicateSpec(Strict):
    """A predicate with its kind: ``symbolic`` only, ``derived`` from geometry by the
    abstraction function (``relation``), or decided at execution time by an attribute
    ``classifier`` (``module:callable``)."""

    args: list[Ident] = Field(default_factory=list, description="argument types")
    kind: PredicateKind = "symbolic"
    relation: Relation | None = None
    classifier: EntryPoint | None = None
    description: str | None = None

    @model_validator(mode="after")
    def _kind_fields(self) -> PredicateSpec:
        if self.kind == "derived" and self.relation is None:
            raise rule("a derived predicate needs 'relation' (on, in, in_room or near)", "kind")
        if self.kind != "derived" and self.relation is not None:
            raise rule("'relation' is only for predicates of kind 'derived'", "relation")
        if self.kind != "classifier" and self.classifier is not None:
            raise rule("'classifier' is only for predicates of kind 'classifier'", "classifier")
        return self


# ------------------------------------------------------------------------ envelope


class FaceYaw(Strict):
    """The base yaw that points the robot's +x axis at ``face``, within ``tol`` radians."""

    face: Ref
    tol: NonNegative = 0.3


class BaseRegion(Strict):
    """Where the base may stand: a box of x, y in the frame of ``relative_to`` and a yaw,
    either a range in that frame or ``{face: obj, tol}``."""

    relative_to: Ref
    x: Range
    y: Range
    yaw: Range | FaceYaw = (-3.141592653589793, 3.141592653589793)


class Tolerance(Strict):
    xyz: NonNegative = Field(default=0.01, description="position tolerance, m")
    rpy: NonNegative = Field(default=0.05, description="orientation tolerance, rad (pi: any)")


class ToolFrame(Strict):
    """A frame on a held object (the eraser's face, the knife's blade) that is
    positioned instead of the tip."""

    object: Ref
    frame: Ident


class TipTarget(Strict):
    """Where the tip (or a tool frame on a held object) must be: a pose in the frame of
    ``relative_to`` (an object, a held object, ``?param``, or a named ``frame`` on it).
    In a termination, ``relative_to: initiation`` states the pose *given* the initiation:
    where the tip ends relative to where it started."""

    group: Ref | None = Field(default=None, description="group name or ?hand parameter; "
                              "default: the robot's only group with a tip")
    relative_to: Ref
    frame: Ident | None = None
    tool: ToolFrame | None = None
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)
    tol: Tolerance = Field(default_factory=Tolerance)


class Initiation(Strict):
    base: BaseRegion | None = None
    tip: TipTarget | list[TipTarget] | None = None
    configuration: dict[Ident, Ident] | None = Field(
        default=None, description="named configuration a group must start in")


class BaseDisplacement(Strict):
    """A known base motion during the skill, in the base frame at initiation."""

    displacement: Vec3 = Field(description="dx, dy, dyaw")


class Termination(Strict):
    base: BaseDisplacement | BaseRegion | None = None
    tip: TipTarget | list[TipTarget] | None = None


class SweepBox(Strict):
    """A box the skill sweeps while it runs; it must be free of obstacles."""

    relative_to: Ref
    box: Vec3
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)


class PoseSpec(Strict):
    relative_to: Ref = "world"
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)


class ModelChange(Strict):
    """An articulated object switches static model (a door's closed slab becomes open)."""

    model: Ref
    from_: Ident = Field(alias="from")
    to: Ident


class AttachChange(Strict):
    """The object becomes rigidly attached to the group's tip (a grasp)."""

    attach: Ref
    group: Ref | None = None


class DetachChange(Strict):
    """The held object is released; with ``onto`` at a placement sampled on that surface."""

    detach: Ref
    onto: Ref | None = None


class ReleaseChange(Strict):
    """A part of an object (a jar's lid) comes off and goes to ``to``."""

    release: Ident = Field(description="part name, declared in the object's 'parts'")
    of: Ref
    to: PoseSpec


def _change_tag(v: Any) -> str | None:
    keys = v.keys() if isinstance(v, dict) else [k for k in ("model", "attach", "detach",
                                                              "release") if hasattr(v, k)]
    for key in ("model", "attach", "detach", "release"):
        if key in keys:
            return key
    return None


Change = Annotated[
    Annotated[ModelChange, Tag("model")]
    | Annotated[AttachChange, Tag("attach")]
    | Annotated[DetachChange, Tag("detach")]
    | Annotated[ReleaseChange, Tag("release")],
    Discriminator(_change_tag, custom_error_type="change_kind",
                  custom_error_message="a change needs one of: model, attach, detach, release"),
]


class Envelope(Strict):
    """The kinematic projection of the skill's initiation and termination, plus the
    volume it sweeps and its nominal geometric effects."""

    initiation: Initiation = Field(default_factory=Initiation)
    termination: Termination = Field(default_factory=Termination)
    sweep: list[SweepBox] = Field(default_factory=list)
    changes: list[Change] = Field(default_factory=list)


# ------------------------------------------------------------- grasps, head, tail


class Symmetry(Strict):
    """``count`` alternatives rotated evenly about the object's ``axis``."""

    axis: Literal["x", "y", "z"] = "z"
    count: Annotated[int, Field(ge=1, le=64)] = 1


class Approach(Strict):
    direction: Vec3 = Field(default=(0.0, 0.0, 1.0), description="in the tip frame")
    distance: NonNegative = 0.1


class GraspPose(Strict):
    """The tip pose in the grasped object's frame."""

    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)


class GraspSet(Strict):
    """The grasps a skill may use on ``object``: poses, symmetric alternatives and the
    approach; they become the skill's initiation tip targets. With ``frame``, poses are
    relative to that named frame of the object when it has one (a jar's body, a knife's
    handle), so one skill grasps objects of different shapes; else the object frame."""

    object: Ref
    group: Ref | None = None
    frame: Ident | None = None
    poses: list[GraspPose] = Field(min_length=1)
    symmetry: Symmetry = Field(default_factory=Symmetry)
    approach: Approach | None = None
    tol: Tolerance = Field(default_factory=Tolerance)


class Head(Strict):
    """The head motion: a planned motion ending with an optional straight ``approach``."""

    approach: Approach | None = None


class Retreat(Strict):
    direction: Vec3 = Field(default=(0.0, 0.0, -1.0), description="in the tip frame")
    distance: NonNegative = 0.1


class Tail(Strict):
    """The tail motion: an optional straight ``retreat``, ``then`` a named configuration."""

    retreat: Retreat | None = None
    then: Ident | None = None


SkillClass = Literal["motion_planned", "trajectory_playback", "force_control",
                     "learned_policy", "builtin"]


class Implementation(Strict):
    """How the black box is realised. ``sim`` names its simulated implementation
    (checked for form only; never imported by validate or plan)."""

    class_: SkillClass = Field(alias="class")
    sim: EntryPoint | None = None
    trajectory: RelPath | None = Field(default=None, description="playback file, relative "
                                       "to the manifest")
    params: dict[str, Any] = Field(default_factory=dict)


class Navigate(Strict):
    """Marks a navigation skill: the base moves to place ``to``; ``at`` is the predicate
    that tracks the robot's place. Room connectivity becomes preconditions."""

    to: Ref
    at: Ident


class Skill(Strict):
    description: str | None = None
    params: dict[Ident, Ident] = Field(default_factory=dict, description="name -> type")
    pre: list[LiteralExpr] = Field(default_factory=list)
    effects: list[LiteralExpr] = Field(default_factory=list)
    navigate: Navigate | None = None
    envelope: Envelope | None = None
    grasps: GraspSet | None = None
    head: Head | None = None
    tail: Tail | None = None
    implementation: Implementation
    cost: Positive = 1.0


class Manifest(Strict):
    """A robot and its skill inventory (``tasp: 1``)."""

    tasp: int
    name: Ident | None = None
    description: str | None = None
    robot: Robot
    types: dict[Ident, Ident | None] = Field(default_factory=dict,
                                             description="type -> parent type (object)")
    predicates: dict[Ident, list[Ident] | PredicateSpec] = Field(default_factory=dict)
    skills: dict[SkillName, Skill] = Field(min_length=1)

    def predicate(self, name: str) -> PredicateSpec | None:
        spec = self.predicates.get(name)
        if isinstance(spec, list):
            return PredicateSpec(args=spec)
        return spec
