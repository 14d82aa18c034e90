"""The problem: one world and one task, for the robot of a manifest.

World objects are primitive or mesh shapes; articulated objects are named static
models (closed, open) with the current one, plus an optional articulated
``sim_model`` URDF for simulation whose joint values must agree with the models.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, model_validator

from tasp_cli.manifest.common import (
    Ident,
    NonNegative,
    Pose,
    Range,
    RelPath,
    Shape,
    Strict,
    Vec2,
    Vec3,
)
from tasp_cli.manifest.literals import LiteralExpr


class Frame(Strict):
    """A named frame on an object (a tool frame, a handle), in the object's frame."""

    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)


class StaticModel(Strict):
    """One discrete geometric state of an articulated object (a door's closed slab).
    ``frames`` here override the object's frames while this model is current."""

    shapes: list[Shape] = Field(min_length=1)
    frames: dict[Ident, Frame] = Field(default_factory=dict)


class SimModel(Strict):
    """An articulated URDF for simulation; ``states`` maps each static model to the
    joint value at which the URDF matches it."""

    urdf: RelPath
    joint: str
    states: dict[Ident, float] = Field(min_length=1)


class Surface(Strict):
    """A placement region on the object's top: ``size`` [sx, sy] centred at ``xyz`` in
    the object frame (z at the top face). ``slots`` placement symbols are created."""

    size: Vec2
    xyz: Vec3 = (0.0, 0.0, 0.0)
    margin: NonNegative = 0.02
    slots: Annotated[int, Field(ge=1, le=32)] = 1


class WorldObject(Strict):
    """A body in the world. ``type`` makes it a task-level object; without it the body is
    plain geometry (walls, floor). Exactly one of ``shape``, ``shapes``, ``models``."""

    type: Ident | None = None
    pose: Pose = Field(default_factory=Pose)
    shape: Shape | None = None
    shapes: list[Shape] | None = Field(default=None, min_length=1)
    models: dict[Ident, StaticModel] | None = Field(default=None, min_length=1)
    state: Ident | None = Field(default=None, description="current static model")
    sim_model: SimModel | None = None
    movable: bool = False
    mass: NonNegative = Field(default=0.0, description="kg, for simulation; 0 = static")
    padding: NonNegative = Field(default=0.0, description="collision padding, m")
    frames: dict[Ident, Frame] = Field(default_factory=dict)
    surface: Surface | None = None
    parts: dict[Ident, StaticModel] = Field(default_factory=dict,
                                            description="parts a skill may release (a lid)")

    @model_validator(mode="after")
    def _geometry(self) -> WorldObject:
        given = [k for k in ("shape", "shapes", "models") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("an object needs exactly one of 'shape', 'shapes' or 'models'"
                             + (f" (found {', '.join(given)})" if given else ""))
        if self.models is not None and self.state is None:
            raise ValueError("an articulated object with 'models' needs its current 'state'")
        if self.models is None and (self.state is not None or self.sim_model is not None):
            raise ValueError("'state' and 'sim_model' are only for objects with 'models'")
        return self

    @property
    def articulated(self) -> bool:
        return self.models is not None


class Room(Strict):
    """An axis-aligned floor region, in world coordinates."""

    x: Range
    y: Range


class PlaceSpec(Strict):
    """A task-level location for the base. ``base`` is a nominal pose (x, y, yaw); the
    room may be derived from it; ``near`` lists objects reachable from here."""

    room: Ident | None = None
    base: Vec3 | None = None
    near: list[Ident] = Field(default_factory=list)


class Passage(Strict):
    """Rooms joined by a passage; with ``door`` it is passable only while the door is
    in state ``when``."""

    between: tuple[Ident, Ident]
    door: Ident | None = None
    when: Ident | None = None

    @model_validator(mode="after")
    def _door(self) -> Passage:
        if (self.door is None) != (self.when is None):
            raise ValueError("a passage with a 'door' needs 'when' (the door state that lets "
                             "the robot through), and 'when' needs a 'door'")
        return self


class Held(Strict):
    group: Ident
    grasp: Pose = Field(default_factory=Pose, description="object pose in the tip frame")


class RobotStart(Strict):
    base: Vec3 | None = Field(default=None, description="x, y, yaw (planar bases)")
    pose: Pose | None = Field(default=None, description="fixed bases: robot pose in world")
    configuration: Ident | dict[Ident, list[float] | Ident] | None = None
    place: Ident | None = Field(default=None, description="the place the robot starts at")
    holding: dict[Ident, Held] = Field(default_factory=dict)


class Problem(Strict):
    """A world and a task (``tasp: 1``) for the robot and skills of ``manifest``."""

    tasp: int
    name: Ident
    description: str | None = None
    manifest: RelPath
    objects: dict[Ident, WorldObject] = Field(min_length=1)
    rooms: dict[Ident, Room] = Field(default_factory=dict)
    places: dict[Ident, PlaceSpec] = Field(default_factory=dict)
    passages: list[Passage] = Field(default_factory=list)
    robot: RobotStart = Field(default_factory=RobotStart)
    allowed_contacts: list[tuple[Ident, Ident]] = Field(default_factory=list)
    init: list[LiteralExpr] = Field(default_factory=list)
    derive: list[Ident] = Field(default_factory=list,
                                description="predicates whose initial facts come from geometry")
    goal: list[LiteralExpr] = Field(default_factory=list)
    goal_configuration: dict[Ident, list[float] | Ident] | None = None
