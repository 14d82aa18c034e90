"""The abstraction function: symbolic facts read off the problem's geometry.

Why here and in plain Python: the task level needs a handful of facts that follow from
where things are (which room a place is in, what rests on or in what), and computing them
from the YAML poses keeps ``symbolic`` free of PyBullet (docs/architecture.md). Poses come
from the manifest's one resolver (``manifest/poses.py``, the planning world places objects
by the same rules) in its plain-Python arithmetic.

The rules, each a deliberate simplification documented in docs/task-level.md:
- ``on`` / ``in``: A is on B if A's pose is ``relative_to: B`` (directly or through one of
  B's frames), or if the centre of A's footprint lies inside B's surface region and A's
  bottom is within ``ON_TOLERANCE`` of the surface height.
- ``in_room``: the place's nominal base (x, y), or the object's origin, lies in the room box.
- ``near``: the places' ``near`` lists.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from tasp_cli.manifest import poses
from tasp_cli.manifest.common import BoxShape, CylinderShape, Shape, SphereShape
from tasp_cli.manifest.model import PredicateSpec
from tasp_cli.manifest.names import is_subtype
from tasp_cli.manifest.poses import Pose, shapes_of, transform
from tasp_cli.manifest.problem import Problem, WorldObject

__all__ = ["ON_TOLERANCE", "derive_facts", "place_rooms", "rests_on", "room_of", "world_aabb",
           "world_poses"]

Atom = tuple[str, ...]
Vec = tuple[float, float, float]

#: How far above or below a surface an object's bottom may be and still rest on it, m.
ON_TOLERANCE = 0.02


def world_poses(problem: Problem) -> dict[str, Pose]:
    """Every object's pose in the world (the manifest's one resolver, in plain Python)."""
    return poses.world_poses(problem.objects)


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
