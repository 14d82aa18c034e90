"""The demonstration format (docs/demonstrations.md): one record per run of one skill.

A demonstration is what a recording of a black-box skill can give without knowing its
insides: the grounded skill, the robot's base and tips and the objects its arguments
name at the start and at the end, optionally the tip and held-object poses over time,
and whether it worked. Every pose is in the world frame; learning expresses them
relative to whatever frame fits best (tasp_cli.learn). Named things come as lists of
entries with a ``name`` rather than mappings keyed by name, so that one Parquet schema
holds runs of one skill on different objects.

Why pydantic here: the records cross a border (files written by other tools, by a
LeRobot mapping, by ``tasp simulate``), so they are validated strictly, with the
file and line of a bad record.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from tasp_cli.manifest.common import Quat, Strict, Vec3

#: Version of the demonstration format, written in every record.
DEMO_VERSION = 1


class PoseRec(Strict):
    """A world-frame pose: position (m) and unit quaternion ``xyzw``."""

    xyz: Vec3
    quat: Quat = (0.0, 0.0, 0.0, 1.0)


class FrameRec(PoseRec):
    """A named frame of an object (its current static model's), in the world."""

    name: str


class ObjectRec(PoseRec):
    """An object named by the skill's arguments: its pose, its named frames, its static
    model (articulated objects) and the group holding it, if any."""

    name: str
    model: str | None = None
    held_by: str | None = None
    frames: list[FrameRec] = Field(default_factory=list)

    def frame(self, name: str) -> FrameRec | None:
        return next((f for f in self.frames if f.name == name), None)


class TipRec(PoseRec):
    """A joint group's tip link pose."""

    group: str


class StateRec(Strict):
    """The robot and the named objects at one instant."""

    base: Vec3 | None = Field(default=None, description="planar base x, y, yaw (world)")
    tips: list[TipRec] = Field(default_factory=list)
    objects: list[ObjectRec] = Field(default_factory=list)

    def tip(self, group: str) -> TipRec | None:
        return next((t for t in self.tips if t.group == group), None)

    def object(self, name: str) -> ObjectRec | None:
        return next((o for o in self.objects if o.name == name), None)


class SweepRec(Strict):
    """The tips and the held objects at time ``t`` (s from the skill's start)."""

    t: float
    tips: list[TipRec] = Field(default_factory=list)
    held: list[ObjectRec] = Field(default_factory=list)


class Demonstration(Strict):
    """One run of one grounded skill, successful or not."""

    tasp_demo: Literal[1] = DEMO_VERSION
    skill: str = Field(min_length=1)
    args: dict[str, str] = Field(default_factory=dict, description="parameter -> object")
    success: bool
    reason: str = ""
    start: StateRec
    end: StateRec
    sweep: list[SweepRec] = Field(default_factory=list)
    source: dict[str, str | int | float] = Field(default_factory=dict,
                                                 description="where the run came from")
