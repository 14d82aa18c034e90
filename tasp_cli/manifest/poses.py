"""The one resolver of a problem's poses: which frames and shapes an object has now, and
where each object is, through ``relative_to`` and a parent's frame.

Why in the manifest package: the task level (``symbolic/abstraction.py``, plain Python,
before numpy is imported) and the planning world (``world/objects.py``, numpy
quaternions) both place the problem's objects by the same rules, and both may import
``manifest``. The rules are written once here; each side brings its own arithmetic as
a :class:`PoseAlgebra`, so that neither has to take the other's (numpy on the task
level's start-up path, or rounding different from the world's).

The rules: a pose ``relative_to: world`` (or to no known object) is its own local pose;
otherwise it is the parent's pose, then the parent's named ``frame`` (of the parent's
current static model, falling back to its own frames; an unknown frame adds nothing,
validate reports it), then the local pose. Cycles are rejected by validate; the
resolver still stops following a chain after ``MAX_DEPTH`` parents.

:class:`Pose` is the plain-Python algebra's transform (metres, URDF ``rpy``: fixed axes
X, Y, Z, so R = Rz Ry Rx); the other pure-Python checks (``check_world.py``,
``check_places.py``) turn ``rpy`` with the same :func:`rotation`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Generic, Protocol, TypeVar

from tasp_cli.manifest.common import Pose as PoseSpec
from tasp_cli.manifest.common import Shape
from tasp_cli.manifest.problem import Frame, WorldObject

Vec = tuple[float, float, float]
P = TypeVar("P")

#: Parents followed at most along one ``relative_to`` chain.
MAX_DEPTH = 64


def frames_of(obj: WorldObject, model: str | None = None) -> dict[str, Frame]:
    """The object's named frames; those of static model ``model`` (default: its
    ``state``) override its own."""
    model = obj.state if model is None else model
    out = dict(obj.frames)
    if obj.models and model in obj.models:
        out.update(obj.models[model].frames)
    return out


def shapes_of(obj: WorldObject, model: str | None = None) -> list[Shape]:
    """The object's shapes, or those of static model ``model`` (default: its
    ``state``) when it is articulated."""
    if obj.shape is not None:
        return [obj.shape]
    if obj.shapes is not None:
        return list(obj.shapes)
    model = obj.state if model is None else model
    if obj.models and model in obj.models:
        return list(obj.models[model].shapes)
    return []


class PoseAlgebra(Protocol[P]):
    """The arithmetic a side places objects with."""

    def local(self, pose: PoseSpec) -> P:
        """An object's own pose, in its parent's frame (or the world's)."""

    def frame(self, base: P, frame: Frame) -> P:
        """``frame`` of an object posed at ``base``, in the world."""

    def anchored(self, base: P, local: P) -> P:
        """``local`` (an object's own pose) in a frame posed at ``base``, in the world."""


@dataclass
class Resolver(Generic[P]):
    """World poses of ``objects`` in ``algebra``'s terms, each computed once."""

    objects: Mapping[str, WorldObject]
    algebra: PoseAlgebra[P]

    def __post_init__(self) -> None:
        self._poses: dict[str, P] = {}

    def local(self, name: str) -> P:
        return self.algebra.local(self.objects[name].pose)

    def pose(self, name: str, depth: int = 0) -> P:
        if name in self._poses:
            return self._poses[name]
        spec = self.objects[name].pose
        rel = spec.relative_to
        local = self.local(name)
        if rel == "world" or rel not in self.objects or depth >= MAX_DEPTH:
            self._poses[name] = local
            return local
        base = self.pose(rel, depth + 1)
        if spec.frame:
            frame = frames_of(self.objects[rel]).get(spec.frame)
            if frame is not None:
                base = self.algebra.frame(base, frame)
        self._poses[name] = out = self.algebra.anchored(base, local)
        return out

    def all(self) -> dict[str, P]:
        """Every object's pose, in the objects' order."""
        return {name: self.pose(name) for name in self.objects}


# ---------------------------------------------------------------- plain Python

@dataclass(frozen=True)
class Pose:
    """A rigid transform: rotation rows and translation, in plain floats.

    Why not numpy: the task level is compiled (and its first search started, see
    refine/prefetch.py) before the geometric stack is imported; these few dozen 3x3
    products do not need numpy, and leaving it out keeps its import off that path.
    """

    rot: tuple[Vec, Vec, Vec]
    pos: Vec

    def __matmul__(self, other: Pose) -> Pose:
        a, b = self.rot, other.rot
        rot = tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3))
                    for i in range(3))
        return Pose(rot, self.apply(other.pos))  # type: ignore[arg-type]

    def apply(self, v: Iterable[float]) -> Vec:
        x, y, z = (float(c) for c in v)
        r, t = self.rot, self.pos
        return (r[0][0] * x + r[0][1] * y + r[0][2] * z + t[0],
                r[1][0] * x + r[1][1] * y + r[1][2] * z + t[1],
                r[2][0] * x + r[2][1] * y + r[2][2] * z + t[2])

    def inverse(self) -> Pose:
        r = self.rot
        rt = ((r[0][0], r[1][0], r[2][0]), (r[0][1], r[1][1], r[2][1]),
              (r[0][2], r[1][2], r[2][2]))
        t = self.pos
        return Pose(rt, tuple(-sum(rt[i][k] * t[k] for k in range(3))  # type: ignore[arg-type]
                              for i in range(3)))

    def column(self, j: int) -> Vec:
        """The world direction of the frame's axis j (0 = x)."""
        return (self.rot[0][j], self.rot[1][j], self.rot[2][j])


IDENTITY = Pose(((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)), (0.0, 0.0, 0.0))


def rotation(rpy: Iterable[float]) -> tuple[Vec, Vec, Vec]:
    """R = Rz(yaw) Ry(pitch) Rx(roll), as URDF's fixed-axis rpy."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), \
        math.cos(y), math.sin(y)
    return ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
            (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
            (-sp, cp * sr, cp * cr))


def transform(xyz: Iterable[float], rpy: Iterable[float]) -> Pose:
    x, y, z = (float(v) for v in xyz)
    return Pose(rotation(rpy), (x, y, z))


class PlainAlgebra:
    """:class:`Pose` arithmetic (a quaternion is read as its rpy)."""

    def local(self, pose: PoseSpec) -> Pose:
        return transform(pose.xyz, pose.orientation_rpy())

    def frame(self, base: Pose, frame: Frame) -> Pose:
        return base @ transform(frame.xyz, frame.rpy)

    def anchored(self, base: Pose, local: Pose) -> Pose:
        return base @ local


def world_poses(objects: Mapping[str, WorldObject]) -> dict[str, Pose]:
    """Every object's pose in the world, in plain Python."""
    return Resolver(objects, PlainAlgebra()).all()
