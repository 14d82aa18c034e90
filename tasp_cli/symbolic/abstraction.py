"""The abstraction function: symbolic facts read off the problem's geometry.

Why here and in plain Python: the task level needs a handful of facts that follow from
where things are (which room a place is in, what rests on or in what), and computing them
from the YAML poses keeps ``symbolic`` free of PyBullet (docs/architecture.md). Poses follow
the manifest conventions: metres, URDF ``rpy`` (fixed axes X, Y, Z, so R = Rz Ry Rx), frames
named by object, per static model where the object is articulated.

The rules, each a deliberate simplification documented in docs/task-level.md:
- ``on`` / ``in``: A is on B if A's pose is ``relative_to: B`` (directly or through one of
  B's frames), or if the centre of A's footprint lies inside B's surface region and A's
  bottom is within ``ON_TOLERANCE`` of the surface height.
- ``in_room``: the place's nominal base (x, y), or the object's origin, lies in the room box.
- ``near``: the places' ``near`` lists.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from tasp_cli.manifest.common import BoxShape, CylinderShape, Shape, SphereShape
from tasp_cli.manifest.model import PredicateSpec
from tasp_cli.manifest.names import is_subtype
from tasp_cli.manifest.problem import Frame, Problem, WorldObject

Atom = tuple[str, ...]
Vec = tuple[float, float, float]

#: How far above or below a surface an object's bottom may be and still rest on it, m.
ON_TOLERANCE = 0.02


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


def frames_of(obj: WorldObject) -> dict[str, Frame]:
    """The object's named frames; the current static model's frames override its own."""
    out = dict(obj.frames)
    if obj.models and obj.state in obj.models:
        out.update(obj.models[obj.state].frames)
    return out


def shapes_of(obj: WorldObject) -> list[Shape]:
    if obj.shape is not None:
        return [obj.shape]
    if obj.shapes is not None:
        return list(obj.shapes)
    if obj.models and obj.state in obj.models:
        return list(obj.models[obj.state].shapes)
    return []


def world_poses(problem: Problem) -> dict[str, Pose]:
    """Every object's pose in the world (cycles are rejected by validate)."""
    out: dict[str, Pose] = {}

    def pose(name: str, depth: int = 0) -> Pose:
        if name in out:
            return out[name]
        obj = problem.objects[name]
        p = obj.pose
        local = transform(p.xyz, p.orientation_rpy())
        parent = IDENTITY
        if p.relative_to != "world" and p.relative_to in problem.objects and depth < 64:
            parent = pose(p.relative_to, depth + 1)
            if p.frame:
                frame = frames_of(problem.objects[p.relative_to]).get(p.frame)
                if frame is not None:
                    parent = parent @ transform(frame.xyz, frame.rpy)
        out[name] = parent @ local
        return out[name]

    for name in problem.objects:
        pose(name)
    return out


def _half_extents(shape: Shape) -> Vec | None:
    if isinstance(shape, BoxShape):
        bx, by, bz = (float(v) / 2 for v in shape.box)
        return (bx, by, bz)
    if isinstance(shape, CylinderShape):
        r = float(shape.cylinder.radius)
        return (r, r, shape.cylinder.length / 2)
    if isinstance(shape, SphereShape):
        return (float(shape.sphere),) * 3  # type: ignore[return-value]
    return None  # a mesh: its extent needs trimesh, so it counts as a point at its origin


def world_aabb(obj: WorldObject, pose: Pose) -> tuple[Vec, Vec]:
    """Axis-aligned bounds in the world of the object's current shapes."""
    points: list[Vec] = []
    for shape in shapes_of(obj):
        t = pose @ transform(shape.xyz, shape.rpy)
        half = _half_extents(shape)
        if half is None:
            points.append(t.pos)
            continue
        for sx in (-1, 1):
            for sy in (-1, 1):
                for sz in (-1, 1):
                    points.append(t.apply((sx * half[0], sy * half[1], sz * half[2])))
    if not points:
        points = [pose.pos]
    lo = tuple(min(p[i] for p in points) for i in range(3))
    hi = tuple(max(p[i] for p in points) for i in range(3))
    return lo, hi  # type: ignore[return-value]


def rests_on(problem: Problem, poses: Mapping[str, Pose], a: str, b: str) -> bool:
    """The ``on`` rule for object ``a`` and support ``b`` (see the module docstring)."""
    obj, sup = problem.objects[a], problem.objects[b]
    if obj.pose.relative_to == b:
        return True
    surface = sup.surface
    if surface is None:
        return False
    lo, hi = world_aabb(obj, poses[a])
    centre = ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2])
    local = poses[b].inverse().apply(centre)
    dx, dy = local[0] - surface.xyz[0], local[1] - surface.xyz[1]
    if abs(dx) > surface.size[0] / 2 or abs(dy) > surface.size[1] / 2:
        return False
    top = poses[b].apply(surface.xyz)[2]
    return bool(abs(lo[2] - top) <= ON_TOLERANCE)


def place_rooms(problem: Problem) -> dict[str, str | None]:
    """Each place's room: the one it names, else the first room (sorted) holding its base."""
    out: dict[str, str | None] = {}
    for name, place in problem.places.items():
        room = place.room
        if room is None and place.base is not None:
            room = room_of(problem, place.base[0], place.base[1])
        out[name] = room
    return out


def room_of(problem: Problem, x: float, y: float) -> str | None:
    for rname in sorted(problem.rooms):
        r = problem.rooms[rname]
        if r.x[0] <= x <= r.x[1] and r.y[0] <= y <= r.y[1]:
            return rname
    return None


def derive_facts(problem: Problem, specs: Mapping[str, PredicateSpec], wanted: Iterable[str],
                 objects: Mapping[str, str], types: Mapping[str, str | None]) -> set[Atom]:
    """Facts of the ``wanted`` derived predicates, typed against ``objects`` (task objects,
    with rooms among them when an ``in_room`` predicate is derived)."""
    poses = world_poses(problem)
    facts: set[Atom] = set()

    def fits(name: str, t: str) -> bool:
        return name in objects and is_subtype(dict(types), objects[name], t)

    for pred in wanted:
        spec = specs[pred]
        if spec.relation is None or len(spec.args) != 2:
            continue
        t0, t1 = spec.args
        if spec.relation in ("on", "in"):
            for a in sorted(problem.objects):
                for b in sorted(problem.objects):
                    if a != b and fits(a, t0) and fits(b, t1) and rests_on(problem, poses, a, b):
                        facts.add((pred, a, b))
        elif spec.relation == "in_room":
            rooms = place_rooms(problem)
            for place, room in rooms.items():
                if room and fits(place, t0) and fits(room, t1):
                    facts.add((pred, place, room))
            for name in sorted(problem.objects):
                x, y = poses[name].pos[0], poses[name].pos[1]
                room = room_of(problem, x, y)
                if room and fits(name, t0) and fits(room, t1):
                    facts.add((pred, name, room))
        elif spec.relation == "near":
            for place, ps in problem.places.items():
                for obj in ps.near:
                    if fits(place, t0) and fits(obj, t1):
                        facts.add((pred, place, obj))
                    elif fits(obj, t0) and fits(place, t1):
                        facts.add((pred, obj, place))
    return facts
