"""Geometric sanity of a problem: what a robotics engineer gets wrong by a sign or a frame.

Placement surfaces that overhang their object or float above it (world z given
where object z was meant), margins that leave no room to place anything, places
whose base pose lies outside their room, a robot that starts outside every room.
Pure Python on the shapes' bounding boxes: no trimesh, no PyBullet, so validation
stays fast; objects with meshes skip the extent checks (their size is unknown here).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from tasp_cli.manifest.common import BoxShape, CylinderShape, MeshShape, SphereShape
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.manifest.poses import Pose, rotation
from tasp_cli.manifest.problem import Room, WorldObject
from tasp_cli.manifest.report import Reporter

#: Slack for extents and containment, m (a surface flush with a box edge is fine).
TOL = 0.005

Box3 = tuple[tuple[float, float, float], tuple[float, float, float]]


def check_geometry(r: Reporter, lp: LoadedProblem) -> None:
    for name, obj in lp.model.objects.items():
        if obj.surface is not None:
            _surface(r, name, obj)
    _places(r, lp)


def _rotate(v: tuple[float, float, float], rpy: tuple[float, float, float]
            ) -> tuple[float, float, float]:
    """``v`` turned by URDF ``rpy`` (the pose resolver's rotation, manifest/poses.py)."""
    return Pose(rotation(rpy), (0.0, 0.0, 0.0)).apply(v)


def _shape_box(shape: Any) -> Box3 | None:
    """Axis-aligned bounds of one shape in its owner's frame, or None for meshes."""
    if isinstance(shape, BoxShape):
        half = tuple(s / 2 for s in shape.box)
    elif isinstance(shape, CylinderShape):
        half = (shape.cylinder.radius, shape.cylinder.radius, shape.cylinder.length / 2)
    elif isinstance(shape, SphereShape):
        half = (shape.sphere,) * 3
    else:
        return None
    corners = [_rotate((sx * half[0], sy * half[1], sz * half[2]), shape.rpy)
               for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    lo = tuple(min(c[i] for c in corners) + shape.xyz[i] for i in range(3))
    hi = tuple(max(c[i] for c in corners) + shape.xyz[i] for i in range(3))
    return (lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2])


def _object_box(obj: WorldObject) -> Box3 | None:
    """Union of the object's shapes over all static models; None if any is a mesh."""
    shapes: list[Any] = [obj.shape] if obj.shape is not None else list(obj.shapes or [])
    for model in (obj.models or {}).values():
        shapes += model.shapes
    if not shapes or any(isinstance(s, MeshShape) for s in shapes):
        return None
    boxes = [b for b in (_shape_box(s) for s in shapes) if b is not None]
    lo = tuple(min(b[0][i] for b in boxes) for i in range(3))
    hi = tuple(max(b[1][i] for b in boxes) for i in range(3))
    return (lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2])


def _span(lo: float, hi: float) -> str:
    return f"[{lo:.3g}, {hi:.3g}]"


def _surface(r: Reporter, name: str, obj: WorldObject) -> None:
    s = obj.surface
    assert s is not None
    sp = ("objects", name, "surface")
    room = [s.size[i] - 2 * s.margin for i in (0, 1)]
    if min(room) <= 0:
        r.error((*sp, "margin"), "bad-surface", f"a margin of {s.margin:g} on each side leaves "
                f"no room on a {s.size[0]:g} x {s.size[1]:g} surface")
    box = _object_box(obj)
    if box is None:
        return
    (x0, y0, z0), (x1, y1, z1) = box
    sx0, sx1 = s.xyz[0] - s.size[0] / 2, s.xyz[0] + s.size[0] / 2
    sy0, sy1 = s.xyz[1] - s.size[1] / 2, s.xyz[1] + s.size[1] / 2
    if sx0 < x0 - TOL or sx1 > x1 + TOL or sy0 < y0 - TOL or sy1 > y1 + TOL:
        r.error((*sp, "size"), "bad-surface", f"the surface spans x {_span(sx0, sx1)}, y "
                f"{_span(sy0, sy1)} but '{name}' spans only x {_span(x0, x1)}, y "
                f"{_span(y0, y1)} (object frame): it overhangs the object")
    if not z0 - TOL <= s.xyz[2] <= z1 + TOL:
        r.error((*sp, "xyz"), "bad-surface", f"the surface height {s.xyz[2]:g} is outside "
                f"'{name}', which spans z {_span(z0, z1)} in its own frame (surface xyz is in "
                "the object frame, not the world)")


def _inside(room: Room, x: float, y: float) -> bool:
    return (room.x[0] - TOL <= x <= room.x[1] + TOL) and (room.y[0] - TOL <= y <= room.y[1] + TOL)


def _rooms_at(rooms: dict[str, Room], x: float, y: float) -> list[str]:
    return [n for n, room in rooms.items() if _inside(room, x, y)]


def _names(items: Iterable[str]) -> str:
    return ", ".join(f"'{n}'" for n in items)


def _places(r: Reporter, lp: LoadedProblem) -> None:
    p = lp.model
    for name, place in p.places.items():
        if place.base is None or place.room not in p.rooms:
            continue
        room = p.rooms[str(place.room)]
        x, y = place.base[0], place.base[1]
        if not _inside(room, x, y):
            inside = _rooms_at(p.rooms, x, y)
            where = f"; it is in {_names(inside)}" if inside else ""
            r.error(("places", name, "base"), "outside-room", f"base ({x:g}, {y:g}) of place "
                    f"'{name}' is outside its room '{place.room}' (x {_span(*room.x)}, y "
                    f"{_span(*room.y)}){where}")
    base = p.robot.base
    if base is None or not p.rooms:
        return
    inside = _rooms_at(p.rooms, base[0], base[1])
    if not inside:
        r.error(("robot", "base"), "outside-room", f"the robot starts at ({base[0]:g}, "
                f"{base[1]:g}), which is in no room ({_names(p.rooms)})")
        return
    start = p.places.get(p.robot.place or "")
    if start is not None and start.room in p.rooms and start.room not in inside:
        r.error(("robot", "base"), "outside-room", f"the robot starts in {_names(inside)}, but "
                f"its start place '{p.robot.place}' is in room '{start.room}'")
