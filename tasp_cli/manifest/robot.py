"""The robot of a manifest: its URDF, base, joint groups, grippers and named configurations.

Why apart from the skills (model.py): the robot side is what the world and motion
code bind to joints; the skill side is what the task level compiles. Both are
re-exported from ``tasp_cli.manifest.model``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from tasp_cli.manifest.common import (
    Ident,
    NonNegative,
    Num,
    Positive,
    RelPath,
    Strict,
    Vec2,
    rule,
)

#: rad/s^2 (m/s^2 for prismatic joints): URDFs carry no acceleration limit, and a
#: gentle one is the safe default for a robot whose limits nobody wrote down
DEFAULT_ACCELERATION = 1.0


class Footprint(Strict):
    """The base's outline on the floor, in the base frame: a ``box: [length, width]``
    centred on the base origin, or a ``polygon`` of [x, y] vertices."""

    box: Vec2 | None = Field(default=None, description="[length along x, width along y], m, "
                             "centred on the base origin")
    polygon: list[Vec2] | None = Field(default=None, min_length=3,
                                       description="[x, y] vertices in the base frame, m")
    padding: NonNegative = Field(default=0.0, description="grown into every side for navigation")

    @model_validator(mode="after")
    def _one(self) -> Footprint:
        if (self.box is None) == (self.polygon is None):
            raise rule("a footprint needs exactly one of 'box' or 'polygon'",
                       None if self.box is None else "polygon")
        return self


class PlanarBase(Strict):
    """A mobile base moving in the plane through three virtual URDF joints (x, y, yaw)."""

    kind: Literal["planar"] = Field(description="'planar': the base moves in x, y and yaw")
    joints: tuple[str, str, str] = Field(description="the URDF joints for x, y and yaw, in order "
                                         "(prismatic, prismatic, revolute or continuous)")
    footprint: Footprint = Field(description="the outline used for navigation on the floor")


class FixedBase(Strict):
    """A base bolted to the world at the problem's robot pose (default: the origin)."""

    kind: Literal["fixed"] = Field(description="'fixed': the base never moves")


Base = Annotated[PlanarBase | FixedBase, Field(discriminator="kind")]


class Gripper(Strict):
    """Gripper joints with their open and closed values (same order as ``joints``)."""

    joints: list[str] = Field(min_length=1, description="URDF joints of the fingers")
    open: list[Num] = Field(description="joint values when open, one per joint, within limits")
    closed: list[Num] = Field(description="joint values when closed, one per joint")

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
    a hand as a parameter (``Grasp($obj, $hand)`` on a bimanual robot)."""

    joints: list[str] = Field(min_length=1, description="movable URDF joints, in the order "
                              "configurations list their values; a joint is in one group only")
    tip: str | None = Field(default=None, description="URDF link positioned by envelopes")
    gripper: Gripper | None = Field(default=None, description="the group's fingers, if any")
    type: Ident | None = Field(default=None, description="makes the group a task-level object "
                               "of this type (a hand a skill can take as a parameter)")


class Robot(Strict):
    """The robot: a URDF plus what the planner needs to know about it."""

    name: Ident = Field(description="the robot's name (PDDL-safe)")
    urdf: RelPath = Field(description="URDF file, relative to the manifest")
    base: Base = Field(description="{kind: planar, ...} or {kind: fixed}")
    groups: dict[Ident, Group] = Field(min_length=1, description="joint groups by name (arms)")
    configurations: dict[Ident, dict[Ident, list[Num]]] = Field(
        default_factory=dict, description="named configurations: group -> joint values, "
        "within the URDF limits")
    allowed_contacts: list[tuple[str, str]] = Field(
        default_factory=list, description="URDF link pairs allowed to touch (self-contacts)")
    padding: NonNegative = Field(default=0.0, description="collision padding of the robot, m")
    acceleration: Positive = Field(
        default=DEFAULT_ACCELERATION, description="acceleration limit of every movable joint, "
        "rad/s^2 or m/s^2 (URDFs give velocity limits only); trajectories are timed under it "
        "and `tasp inspect` checks it")
    accelerations: dict[str, Positive] = Field(
        default_factory=dict, description="per-joint acceleration limits (URDF joint -> "
        "rad/s^2 or m/s^2) that override `acceleration`")

    def acceleration_of(self, joint: str) -> float:
        """The acceleration limit of one joint."""
        return float(self.accelerations.get(joint, self.acceleration))
