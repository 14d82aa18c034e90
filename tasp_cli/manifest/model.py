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
    Cost,
    EntryPoint,
    Ident,
    NonNegative,
    Range,
    Ref,
    RelPath,
    SkillName,
    Strict,
    Vec3,
    rule,
)
from tasp_cli.manifest.literals import LiteralExpr
from tasp_cli.manifest.robot import Base, FixedBase, Footprint, Gripper, Group, PlanarBase, Robot

#: The robot side lives in robot.py; it is re-exported here with the skill side.
__all__ = [
    "Approach", "AttachChange", "Base", "BaseDisplacement", "BaseRegion", "Change", "DetachChange",
    "Envelope", "FaceYaw", "FixedBase", "Footprint", "GraspPose", "GraspSet", "Gripper", "Group",
    "Head", "Implementation", "Initiation", "Manifest", "ModelChange", "Navigate", "PlanarBase",
    "PoseSpec", "PredicateKind", "PredicateSpec", "Relation", "ReleaseChange", "Retreat", "Robot",
    "Skill", "SkillClass", "SweepBox", "Symmetry", "Tail", "Termination", "TipTarget", "Tolerance",
    "ToolFrame",
]

# ---------------------------------------------------------------------- predicates

PredicateKind = Literal["symbolic", "derived", "classifier"]
Relation = Literal["on", "in", "in_room", "near"]


class PredicateSpec(Strict):
    """A predicate with its kind: ``symbolic`` only, ``derived`` from geometry by the
    abstraction function (``relation``), or decided at execution time by an attribute
    ``classifier`` (``module:callable``)."""

    args: list[Ident] = Field(default_factory=list, description="argument types")
    kind: PredicateKind = Field(default="symbolic", description="symbolic | derived | "
                                "classifier")
    relation: Relation | None = Field(default=None, description="for derived predicates: the "
                                      "geometric relation (on, in, in_room, near)")
    classifier: EntryPoint | None = Field(default=None, description="for classifier "
                                          "predicates: module:callable deciding it at "
                                          "execution time (never imported by validate)")
    description: str | None = Field(default=None, description="free text for people")

    @model_validator(mode="after")
    def _kind_fields(self) -> PredicateSpec:
        if self.kind == "derived" and self.relation is None:
            raise rule("a derived predicate needs 'relation' (on, in, in_room or near)", "kind")
        if self.kind != "derived" and self.relation is not None:
            raise rule("'relation' is only for predicates of kind 'derived'", "relation")
        if self.kind == "classifier" and self.classifier is None:
            raise rule("a classifier predicate needs 'classifier' (module:callable)", "kind")
        if self.kind != "classifier" and self.classifier is not None:
            raise rule("'classifier' is only for predicates of kind 'classifier'", "classifier")
        return self


# ------------------------------------------------------------------------ envelope

_REL = "an object name, $param or 'world'"


class FaceYaw(Strict):
    """The base yaw that points the robot's +x axis at ``face``, within ``tol`` radians."""

    face: Ref = Field(description="the object (or $param) the robot's +x axis points at")
    tol: NonNegative = Field(default=0.3, description="allowed yaw error, rad")


class BaseRegion(Strict):
    """Where the base may stand: a box of x, y in the frame of ``relative_to``, or an
    annulus (``radius``) around that frame's origin, and a yaw, either a range in that
    frame or ``{face: obj, tol}``. Why an annulus: an arm reaches a target from any side
    within a distance band, which a box around the target states only with its corners
    out of reach."""

    relative_to: Ref = Field(description=f"frame of the region: {_REL}")
    x: Range | None = Field(default=None, description="[min, max] of the base x in that "
                            "frame, m (a box, with y)")
    y: Range | None = Field(default=None, description="[min, max] of the base y in that "
                            "frame, m (a box, with x)")
    radius: Range | None = Field(default=None, description="[min, max] distance of the base "
                                 "origin from the frame's origin, m (an annulus, instead of "
                                 "x and y)")
    yaw: Range | FaceYaw = Field(default=(-3.141592653589793, 3.141592653589793),
                                 description="[min, max] in that frame, rad, or {face, tol}")

    @model_validator(mode="after")
    def _one_shape(self) -> BaseRegion:
        box = self.x is not None or self.y is not None
        if self.radius is not None:
            if box:
                raise rule("a base region is a box ('x' and 'y') or an annulus ('radius'), "
                           "not both", "radius")
            if self.radius[0] < 0 or self.radius[1] <= 0:
                raise rule("'radius' is [min, max] with 0 <= min <= max and max > 0", "radius")
        elif self.x is None or self.y is None:
            raise rule("a base region needs 'x' and 'y' (a box) or 'radius' (an annulus)",
                       "y" if self.x is not None else "x")
        return self


class Tolerance(Strict):
    """How close a tip must come to its target."""

    xyz: NonNegative = Field(default=0.01, description="position tolerance, m")
    rpy: NonNegative = Field(default=0.05, description="orientation tolerance, rad (pi: any)")


class ToolFrame(Strict):
    """A frame on a held object (the eraser's face, the knife's blade) that is
    positioned instead of the tip."""

    object: Ref = Field(description="the held object (usually a $param)")
    frame: Ident = Field(description="a frame of that object (its 'frames'), +x out of the "
                         "tool surface")


class TipTarget(Strict):
    """Where the tip (or a tool frame on a held object) must be: a pose in the frame of
    ``relative_to`` (an object, a held object, ``$param``, or a named ``frame`` on it).
    In a termination, ``relative_to: initiation`` states the pose *given* the initiation:
    where the tip ends relative to where it started."""

    group: Ref | None = Field(default=None, description="group name or $hand parameter; "
                              "default: the robot's only group with a tip")
    relative_to: Ref = Field(description=f"{_REL}; in a termination also 'initiation'")
    frame: Ident | None = Field(default=None, description="a named frame of the relative_to "
                                "object (per static model)")
    tool: ToolFrame | None = Field(default=None, description="position this frame of a held "
                                   "object instead of the tip")
    xyz: Vec3 = Field(default=(0.0, 0.0, 0.0), description="target position, m")
    rpy: Vec3 = Field(default=(0.0, 0.0, 0.0), description="target orientation, rad (URDF "
                      "fixed axes X, Y, Z)")
    tol: Tolerance = Field(default_factory=Tolerance, description="how close is close enough")
    via: list[Vec3] = Field(default_factory=list, description="in a termination relative to "
                            "the initiation: positions (in that frame, m) the nominal motion "
                            "passes through on its way, in order (a dip before a lift)")


class Initiation(Strict):
    """Where the skill may start: the kinematic part of its initiation condition."""

    base: BaseRegion | None = Field(default=None, description="where the base may stand")
    tip: TipTarget | list[TipTarget] | None = Field(default=None, description="where the tip "
                                                    "(one per arm) must be")
    configuration: dict[Ident, Ident] | None = Field(
        default=None, description="named configuration a group must start in")


class BaseDisplacement(Strict):
    """A known base motion during the skill, in the base frame at initiation."""

    displacement: Vec3 = Field(description="dx, dy, dyaw")


class Termination(Strict):
    """Where the skill nominally ends, often given the initiation."""

    base: BaseDisplacement | BaseRegion | None = Field(default=None, description="a base "
                                                       "displacement or region")
    tip: TipTarget | list[TipTarget] | None = Field(default=None, description="where the tip "
                                                    "ends; relative_to: initiation for 'from "
                                                    "where it started'")


class SweepBox(Strict):
    """A box the skill sweeps while it runs; it must be free of obstacles."""

    relative_to: Ref = Field(description=f"{_REL} or 'initiation' (the tip at the start)")
    box: Vec3 = Field(description="full extents [sx, sy, sz], m, centred on xyz")
    xyz: Vec3 = Field(default=(0.0, 0.0, 0.0), description="box centre in that frame, m")
    rpy: Vec3 = Field(default=(0.0, 0.0, 0.0), description="box orientation, rad")


class PoseSpec(Strict):
    """A pose in the frame of ``relative_to``."""

    relative_to: Ref = Field(default="world", description=_REL)
    xyz: Vec3 = Field(default=(0.0, 0.0, 0.0), description="position, m")
    rpy: Vec3 = Field(default=(0.0, 0.0, 0.0), description="orientation, rad")


class ModelChange(Strict):
    """An articulated object switches static model (a door's closed slab becomes open)."""

    model: Ref = Field(description="the articulated object (usually a $param)")
    from_: Ident = Field(alias="from", description="its static model before the skill")
    to: Ident = Field(description="its static model after the skill")


class AttachChange(Strict):
    """The object becomes rigidly attached to the group's tip (a grasp)."""

    attach: Ref = Field(description="the object grasped")
    group: Ref | None = Field(default=None, description="group name or $hand; default: the "
                              "only group with a tip")


class DetachChange(Strict):
    """The held object is released; with ``onto`` at a placement sampled on that surface."""

    detach: Ref = Field(description="the held object released")
    onto: Ref | None = Field(default=None, description="the object whose 'surface' receives it")


class ReleaseChange(Strict):
    """A part of an object (a jar's lid) comes off and goes to ``to``."""

    release: Ident = Field(description="part name, declared in the object's 'parts'")
    of: Ref = Field(description="the object the part comes off")
    to: PoseSpec = Field(description="where the part ends up")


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

    initiation: Initiation = Field(default_factory=Initiation, description="where it may start")
    termination: Termination = Field(default_factory=Termination, description="where it ends")
    sweep: list[SweepBox] = Field(default_factory=list, description="boxes it sweeps (kept "
                                  "free of obstacles)")
    changes: list[Change] = Field(default_factory=list, description="its nominal geometric "
                                  "effects: model, attach, detach, release")


# ------------------------------------------------------------- grasps, head, tail


class Symmetry(Strict):
    """``count`` alternatives rotated evenly about the object's ``axis``."""

    axis: Literal["x", "y", "z"] = Field(default="z", description="axis of the object frame")
    count: Annotated[int, Field(ge=1, le=64)] = Field(default=1, description="number of "
                                                      "alternatives over a full turn")


class Approach(Strict):
    """A straight final motion into the pose: along ``direction``, over ``distance``."""

    direction: Vec3 = Field(default=(0.0, 0.0, 1.0), description="in the tip frame")
    distance: NonNegative = Field(default=0.1, description="length of the straight motion, m")


class GraspPose(Strict):
    """The tip pose in the grasped object's frame. A ``family`` name makes the choice of
    pose a task-level symbol: the task planner picks the family, refinement samples only
    that pose's symmetric alternatives, and a learned fact can name it ("Place(x, shelf)
    is infeasible while x is held with top")."""

    xyz: Vec3 = Field(default=(0.0, 0.0, 0.0), description="tip position, m")
    rpy: Vec3 = Field(default=(0.0, 0.0, 0.0), description="tip orientation, rad")
    family: Ident | None = Field(default=None, description="grasp family name (a task-level "
                                 "symbol when given: top, side)")


class GraspSet(Strict):
    """The grasps a skill may use on ``object``: poses, symmetric alternatives and the
    approach; they become the skill's initiation tip targets. With ``frame``, poses are
    relative to that named frame of the object when it has one (a jar's body, a knife's
    handle), so one skill grasps objects of different shapes; else the object frame."""

    object: Ref = Field(description="the object grasped (usually a $param)")
    group: Ref | None = Field(default=None, description="group name or $hand")
    frame: Ident | None = Field(default=None, description="grasp relative to this frame of the "
                                "object when it has one, else the object frame")
    poses: list[GraspPose] = Field(min_length=1, description="tip poses in that frame")
    symmetry: Symmetry = Field(default_factory=Symmetry, description="rotated alternatives")
    approach: Approach | None = Field(default=None, description="straight final approach")
    tol: Tolerance = Field(default_factory=Tolerance, description="tip tolerance")


class Head(Strict):
    """The head motion: a planned motion ending with an optional straight ``approach``."""

    approach: Approach | None = Field(default=None, description="straight final approach")


class Retreat(Strict):
    """A straight motion out of the termination: along ``direction``, over ``distance``."""

    direction: Vec3 = Field(default=(0.0, 0.0, -1.0), description="in the tip frame")
    distance: NonNegative = Field(default=0.1, description="length of the straight motion, m")


class Tail(Strict):
    """The tail motion: an optional straight ``retreat``, ``then`` a named configuration."""

    retreat: Retreat | None = Field(default=None, description="straight motion out first")
    then: Ident | None = Field(default=None, description="named configuration to end in")


SkillClass = Literal["motion_planned", "trajectory_playback", "force_control",
                     "learned_policy", "builtin"]


class Implementation(Strict):
    """How the black box is realised. ``sim`` names its simulated implementation
    (checked for form only; never imported by validate or plan)."""

    class_: SkillClass = Field(alias="class", description="motion_planned | "
                               "trajectory_playback | force_control | learned_policy | builtin")
    sim: EntryPoint | None = Field(default=None, description="module:callable of the simulated "
                                   "implementation (used by tasp simulate only)")
    trajectory: RelPath | None = Field(default=None, description="playback file, relative "
                                       "to the manifest")
    params: dict[str, Any] = Field(default_factory=dict, description="passed to the "
                                   "implementation as they are")


class Navigate(Strict):
    """Marks a navigation skill: the base moves to place ``to``; ``at`` is the predicate
    that tracks the robot's place. Room connectivity becomes preconditions."""

    to: Ref = Field(description="the destination parameter ($place)")
    at: Ident = Field(description="the one-argument predicate that holds at the robot's place")


class Skill(Strict):
    """One black-box skill: its symbolic operator, its envelope and how it runs."""

    description: str | None = Field(default=None, description="free text for people")
    params: dict[Ident, Ident] = Field(default_factory=dict, description="name -> type")
    pre: list[LiteralExpr] = Field(default_factory=list, description="preconditions "
                                   "(literals over $params)")
    effects: list[LiteralExpr] = Field(default_factory=list, description="effects (literals; "
                                       "'not' deletes)")
    navigate: Navigate | None = Field(default=None, description="makes this the navigation "
                                      "skill")
    envelope: Envelope | None = Field(default=None, description="its kinematic envelope")
    grasps: GraspSet | None = Field(default=None, description="grasps it may use")
    head: Head | None = Field(default=None, description="how the head motion ends")
    tail: Tail | None = Field(default=None, description="the tail motion after it")
    implementation: Implementation = Field(description="how the black box is realised")
    cost: Cost = Field(default=1.0, description="action cost for plan quality")


class Manifest(Strict):
    """A robot and its skill inventory (``tasp: 1``)."""

    tasp: int = Field(description="format version: 1")
    name: Ident | None = Field(default=None, description="the manifest's name")
    description: str | None = Field(default=None, description="free text for people")
    robot: Robot = Field(description="the robot")
    types: dict[Ident, Ident | None] = Field(default_factory=dict,
                                             description="type -> parent type (object)")
    predicates: dict[Ident, list[Ident] | PredicateSpec] = Field(
        default_factory=dict, description="name -> argument types, or a full spec")
    skills: dict[SkillName, Skill] = Field(min_length=1, description="skill name -> skill "
                                           "(CamelCase allowed)")

    def predicate(self, name: str) -> PredicateSpec | None:
        spec = self.predicates.get(name)
        if isinstance(spec, list):
            return PredicateSpec(args=spec)
        return spec
