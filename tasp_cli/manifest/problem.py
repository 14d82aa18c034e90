"""The problem: one world and one task, for the robot of a manifest.

World objects are primitive or mesh shapes; articulated objects are named static
models (closed, open) with the current one, plus an optional articulated
``sim_model`` URDF for simulation whose joint values must agree with the models.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import Field, model_validator

from tasp_cli.manifest.common import (
    Ident,
    Mass,
    NonNegative,
    Num,
    Pose,
    Range,
    RelPath,
    Shape,
    Strict,
    Vec2,
    Vec3,
    rule,
)
from tasp_cli.manifest.literals import LiteralExpr

#: The mass a movable object gets when the problem gives none, kg (a cup, an eraser).
DEFAULT_MOVABLE_MASS = 0.1


class Frame(Strict):
    """A named frame on an object (a tool frame, a handle), in the object's frame."""

    xyz: Vec3 = Field(default=(0.0, 0.0, 0.0), description="origin in the object frame, m")
    rpy: Vec3 = Field(default=(0.0, 0.0, 0.0), description="orientation, rad (a tool frame's "
                      "+x points out of the tool surface)")


class StaticModel(Strict):
    """One discrete geometric state of an articulated object (a door's closed slab).
    ``frames`` here override the object's frames while this model is current."""

    shapes: list[Shape] = Field(min_length=1, description="the geometry in this state")
    frames: dict[Ident, Frame] = Field(default_factory=dict, description="named frames in this "
                                       "state (override the object's)")


class SimModel(Strict):
    """An articulated URDF for simulation; ``states`` maps each static model to the
    joint value at which the URDF matches it."""

    urdf: RelPath = Field(description="articulated URDF, relative to the problem")
    joint: str = Field(description="the URDF joint that moves between the states")
    states: dict[Ident, Num] = Field(min_length=1, description="static model -> joint value "
                                       "(within the joint's limits)")


class Surface(Strict):
    """A placement region on the object's top: ``size`` [sx, sy] centred at ``xyz`` in
    the object frame (z at the top face). ``slots`` placement symbols are created."""

    size: Vec2 = Field(description="[sx, sy] of the region, m, within the object's footprint")
    xyz: Vec3 = Field(default=(0.0, 0.0, 0.0), description="region centre in the object frame, "
                      "z at the supporting face, m")
    margin: NonNegative = Field(default=0.02, description="kept free along every edge, m")
    slots: Annotated[int, Field(ge=1, le=32)] = Field(default=1, description="placement "
                                                      "symbols created on it")


class WorldObject(Strict):
    """A body in the world. ``type`` makes it a task-level object; without it the body is
    plain geometry (walls, floor). Exactly one of ``shape``, ``shapes``, ``models``."""

    type: Ident | None = Field(default=None, description="a manifest type: makes the body a "
                               "task-level object")
    pose: Pose = Field(default_factory=Pose, description="where the object frame is")
    shape: Shape | None = Field(default=None, description="one shape")
    shapes: list[Shape] | None = Field(default=None, min_length=1, description="several shapes")
    models: dict[Ident, StaticModel] | None = Field(default=None, min_length=1,
                                                    description="static models by name "
                                                    "(articulated objects)")
    state: Ident | None = Field(default=None, description="current static model")
    sim_model: SimModel | None = Field(default=None, description="articulated URDF for "
                                       "simulation, agreeing with the static models")
    movable: bool = Field(default=False, description="a skill may pick it up and move it")
    mass: Mass = Field(default=0.0, description="kg, for simulation. Movable objects "
                              f"default to {DEFAULT_MOVABLE_MASS} kg and need a mass > 0; fixed "
                              "objects are static (mass 0) and take no mass")
    padding: NonNegative = Field(default=0.0, description="collision padding, m")
    frames: dict[Ident, Frame] = Field(default_factory=dict, description="named frames "
                                       "(handles, tool faces)")
    surface: Surface | None = Field(default=None, description="where objects may be placed")
    parts: dict[Ident, StaticModel] = Field(default_factory=dict,
                                            description="parts a skill may release (a lid)")

    @model_validator(mode="before")
    @classmethod
    def _default_mass(cls, data: Any) -> Any:
        """Movable objects without a mass get DEFAULT_MOVABLE_MASS.

        Why: mass 0 is a static body in PyBullet, so a movable object left at the
        old default could not be carried in simulation; fixed objects stay static.
        """
        movable = data.get("movable") if isinstance(data, dict) else None
        if isinstance(movable, str):  # pydantic reads 'yes', 'on', 'true'... as True
            movable = movable.lower() in ("1", "on", "t", "true", "y", "yes")
        if movable is True and "mass" not in data:
            return {**data, "mass": DEFAULT_MOVABLE_MASS}
        return data

    @model_validator(mode="after")
    def _geometry(self) -> WorldObject:
        given = [k for k in ("shape", "shapes", "models") if getattr(self, k) is not None]
        if len(given) != 1:
            raise rule("an object needs exactly one of 'shape', 'shapes' or 'models'"
                       + (f" (found {' and '.join(given)})" if given else ""),
                       given[1] if len(given) > 1 else None)
        if self.models is not None and self.state is None:
            raise rule("an articulated object with 'models' needs its current 'state'", "models")
        for key in ("state", "sim_model"):
            if self.models is None and getattr(self, key) is not None:
                raise rule(f"'{key}' is only for articulated objects (with 'models')", key)
        if self.movable and self.mass <= 0:
            raise rule("a movable object needs a mass > 0 (mass 0 is a static body in "
                       f"simulation); leave it out for the default {DEFAULT_MOVABLE_MASS} kg",
                       "mass")
        if not self.movable and self.mass > 0:
            raise rule("'mass' is only for movable objects: fixed objects are static in "
                       "simulation (add 'movable: true' if a skill moves it)", "mass")
        return self

    @property
    def articulated(self) -> bool:
        return self.models is not None


class Room(Strict):
    """An axis-aligned floor region, in world coordinates."""

    x: Range = Field(description="[min, max] in world x, m")
    y: Range = Field(description="[min, max] in world y, m")


class PlaceSpec(Strict):
    """A task-level location for the base. ``base`` is a nominal pose (x, y, yaw); the
    room may be derived from it; ``near`` lists objects reachable from here."""

    room: Ident | None = Field(default=None, description="the room it is in")
    base: Vec3 | None = Field(default=None, description="nominal base pose [x, y, yaw] in the "
                              "world, inside the room")
    near: list[Ident] = Field(default_factory=list, description="objects reachable from here")


class Passage(Strict):
    """Rooms joined by a passage; with ``door`` it is passable only while the door is
    in state ``when``."""

    between: tuple[Ident, Ident] = Field(description="the two rooms it joins")
    door: Ident | None = Field(default=None, description="an articulated object gating it")
    when: Ident | None = Field(default=None, description="the door's static model that lets "
                               "the robot through")

    @model_validator(mode="after")
    def _door(self) -> Passage:
        if (self.door is None) != (self.when is None):
            raise rule("a passage with a 'door' needs 'when' (the door state that lets the "
                       "robot through), and 'when' needs a 'door'",
                       "door" if self.door is not None else "when")
        return self


class Held(Strict):
    """An object in a hand at the start."""

    group: Ident = Field(description="the group holding it")
    grasp: Pose = Field(default_factory=Pose, description="object pose in the tip frame")


class RobotStart(Strict):
    """The robot at the start of the task."""

    base: Vec3 | None = Field(default=None, description="x, y, yaw (planar bases)")
    pose: Pose | None = Field(default=None, description="fixed bases: robot pose in world")
    configuration: Ident | dict[Ident, list[Num] | Ident] | None = Field(
        default=None, description="a named configuration, or group -> values or name")
    place: Ident | None = Field(default=None, description="the place the robot starts at")
    holding: dict[Ident, Held] = Field(default_factory=dict, description="object -> how it is "
                                       "held")


class Problem(Strict):
    """A world and a task (``tasp: 1``) for the robot and skills of ``manifest``."""

    tasp: int = Field(description="format version: 1")
    name: Ident = Field(description="the problem's name")
    description: str | None = Field(default=None, description="free text for people")
    manifest: RelPath = Field(description="the manifest (robot and skills), relative to the "
                              "problem")
    objects: dict[Ident, WorldObject] = Field(min_length=1, description="world objects by name")
    rooms: dict[Ident, Room] = Field(default_factory=dict, description="floor regions by name")
    places: dict[Ident, PlaceSpec] = Field(default_factory=dict, description="base locations "
                                           "by name")
    passages: list[Passage] = Field(default_factory=list, description="how rooms connect")
    robot: RobotStart = Field(default_factory=RobotStart, description="the robot's start")
    allowed_contacts: list[tuple[Ident, Ident]] = Field(default_factory=list, description=
                                                        "object pairs allowed to touch")
    init: list[LiteralExpr] = Field(default_factory=list, description="initial facts (closed "
                                    "world: the rest is false)")
    derive: list[Ident] = Field(default_factory=list,
                                description="predicates whose initial facts come from geometry")
    goal: list[LiteralExpr] = Field(default_factory=list, description="facts to reach")
    goal_configuration: dict[Ident, list[Num] | Ident] | None = Field(
        default=None, description="group -> values or named configuration to end in")
