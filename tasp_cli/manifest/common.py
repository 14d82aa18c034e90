"""Shared building blocks of the language: strict base model, names, vectors, poses, shapes.

Conventions (stated in docs/manifest.md): metres and radians; ``rpy`` as in URDF
(fixed axes X, Y, Z); quaternions ``xyzw``; frames named by object, ``world`` by
default; base yaw about +z; ``face: obj`` means the robot's +x axis points at it.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    StringConstraints,
    Tag,
    model_validator,
)
from pydantic_core import PydanticCustomError

SUPPORTED_VERSIONS = (1,)


class Strict(BaseModel):
    """Every model forbids unknown keys, so a typo is an error, never silently ignored.

    ``.nan`` and ``.inf`` are refused too: a NaN pose passes every comparison-based
    check silently and surfaces much later as a planner failure.
    """

    model_config = ConfigDict(extra="forbid", populate_by_name=True, frozen=True,
                              allow_inf_nan=False)


def rule(message: str, at: str | None = None) -> PydanticCustomError:
    """A model-level rule broken; ``at`` names the key the message is about, so the
    diagnostic points at that key instead of at the whole mapping."""
    return PydanticCustomError("model_rule", "{msg}", {"msg": message, "at": at})


#: PDDL-safe identifier: lower case letter first, then lower case letters, digits, '_' or '-'.
IDENT_PATTERN = r"^[a-z][a-z0-9_-]*$"
#: Skill names may be CamelCase in YAML; their lowercase form lives in the PDDL namespace.
SKILL_NAME_PATTERN = r"^[A-Za-z][A-Za-z0-9_-]*$"
#: The sigil of a skill-parameter reference in the manifest language: ``$name``.
#: Why '$' and not PDDL's '?': a plain scalar may not start with '?' in a YAML flow
#: mapping (``{to: ?to}`` is a complex-key indicator to every stock parser), while
#: ``$name`` is plain YAML 1.2 in block and flow style alike. The PDDL printer turns
#: ``$name`` into ``?name``; nothing else in tasp sees PDDL's notation.
PARAM_SIGIL = "$"
#: A reference to a skill parameter ($name) or to a named object/frame.
REF_PATTERN = r"^\$?[a-z][a-z0-9_-]*$"
#: module.path:callable
ENTRY_POINT_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_.]*$"

Ident = Annotated[str, StringConstraints(pattern=IDENT_PATTERN, max_length=64)]
SkillName = Annotated[str, StringConstraints(pattern=SKILL_NAME_PATTERN, max_length=64)]
Ref = Annotated[str, StringConstraints(pattern=REF_PATTERN, max_length=65)]
EntryPoint = Annotated[str, StringConstraints(pattern=ENTRY_POINT_PATTERN, max_length=200)]
#: A path relative to the file that names it; existence is checked by check.py.
RelPath = Annotated[str, StringConstraints(min_length=1, max_length=1024)]



def is_param(ref: str) -> bool:
    """Whether ``ref`` names a skill parameter (``$name``) rather than an object."""
    return ref.startswith(PARAM_SIGIL)


def param_name(ref: str) -> str:
    """``$name`` -> ``name``."""
    return ref[len(PARAM_SIGIL):]


def param_ref(name: str) -> str:
    """``name`` -> ``$name``."""
    return PARAM_SIGIL + name


def old_param_message(ref: str) -> str:
    """The fix for a parameter written in PDDL's ``?name`` notation."""
    fixed = PARAM_SIGIL + ref[1:]
    return (f"write '{fixed}' instead of '{ref}': tasp parameters are $name (PDDL's ?name "
            "is not plain YAML inside a flow mapping)")


Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


def _ordered(v: tuple[float, float]) -> tuple[float, float]:
    if v[0] > v[1]:
        raise PydanticCustomError("range_order", "range [{lo}, {hi}] has its lower bound above "
                                  "its upper bound", {"lo": v[0], "hi": v[1]})
    return v


#: A closed interval [low, high].
Range = Annotated[tuple[float, float], AfterValidator(_ordered)]
Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]


class Pose(Strict):
    """A rigid pose: position ``xyz`` and URDF-style ``rpy`` (or a quaternion ``xyzw``),
    expressed in the frame of ``relative_to`` (an object name, or ``world``)."""

    xyz: Vec3 = Field(default=(0.0, 0.0, 0.0), description="position, m")
    rpy: Vec3 | None = Field(default=None, description="roll, pitch, yaw, rad (URDF fixed axes "
                             "X, Y, Z); default: no rotation")
    quat: Quat | None = Field(default=None, description="orientation as a quaternion x, y, z, w")
    relative_to: Ref = Field(default="world", description="the object whose frame this is in, "
                             "or 'world'")
    frame: Ref | None = Field(default=None, description="a named frame of the relative_to "
                              "object (per static model: an object in a drawer moves with it)")

    @model_validator(mode="after")
    def _one_orientation(self) -> Pose:
        if self.rpy is not None and self.quat is not None:
            raise rule("give the orientation as 'rpy' or as 'quat', not both", "quat")
        if self.quat is not None:
            import math

            norm = math.sqrt(sum(c * c for c in self.quat))
            if abs(norm - 1.0) > 0.01:
                raise rule(f"quaternion has length {norm:.3g}: give a unit quaternion in the "
                           "order x, y, z, w (identity: [0, 0, 0, 1])", "quat")
        return self

    def orientation_rpy(self) -> Vec3:
        if self.rpy is not None:
            return self.rpy
        if self.quat is not None:
            return quat_to_rpy(self.quat)
        return (0.0, 0.0, 0.0)


def quat_to_rpy(q: Quat) -> Vec3:
    """xyzw quaternion to fixed-axis roll, pitch, yaw (URDF convention)."""
    import math

    x, y, z, w = q
    n = math.sqrt(x * x + y * y + z * z + w * w) or 1.0
    x, y, z, w = x / n, y / n, z / n, w / n
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    sinp = max(-1.0, min(1.0, 2 * (w * y - z * x)))
    pitch = math.asin(sinp)
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return (roll, pitch, yaw)


class _ShapeBase(Strict):
    xyz: Vec3 = Field(default=(0.0, 0.0, 0.0), description="offset in the owner's frame")
    rpy: Vec3 = Field(default=(0.0, 0.0, 0.0), description="rotation in the owner's frame, rad")
    color: tuple[float, float, float, float] | None = Field(
        default=None, description="RGBA in [0, 1], for pictures only")


class BoxShape(_ShapeBase):
    """An axis-aligned box of full extents ``box: [sx, sy, sz]``, centred on its frame."""

    box: tuple[Positive, Positive, Positive] = Field(description="full extents [sx, sy, sz], m")


class CylinderDims(Strict):
    """A cylinder's size."""

    radius: Positive = Field(description="m")
    length: Positive = Field(description="along the z axis, m")


class CylinderShape(_ShapeBase):
    """A cylinder along its frame's z axis, centred on its frame."""

    cylinder: CylinderDims = Field(description="{radius, length}")


class SphereShape(_ShapeBase):
    """A sphere centred on its frame."""

    sphere: Positive = Field(description="radius, m")


class MeshShape(_ShapeBase):
    """A mesh file (OBJ, STL, ...) loaded with trimesh, relative to the YAML file."""

    mesh: RelPath = Field(description="mesh file, relative to the YAML file")
    scale: Vec3 | float = Field(default=1.0, description="scale factor, or one per axis")


def _shape_tag(v: Any) -> str | None:
    if isinstance(v, dict):
        for key in ("box", "cylinder", "sphere", "mesh"):
            if key in v:
                return key
        return None
    for key in ("box", "cylinder", "sphere", "mesh"):
        if hasattr(v, key):
            return key
    return None


Shape = Annotated[
    Annotated[BoxShape, Tag("box")]
    | Annotated[CylinderShape, Tag("cylinder")]
    | Annotated[SphereShape, Tag("sphere")]
    | Annotated[MeshShape, Tag("mesh")],
    Discriminator(_shape_tag, custom_error_type="shape_kind",
                  custom_error_message="a shape needs exactly one of: box, cylinder, sphere, mesh"),
]

BaseKind = Literal["planar", "fixed"]
