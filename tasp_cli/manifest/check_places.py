"""Warnings about places' nominal base poses (``tasp validate``, exit 0).

A place's nominal base pose is where navigation goes when the next step has no base
envelope of its own. Two mistakes pass as valid input and show up only as a failed or
silently changed plan: a base pose inside furniture (the footprint overlaps fixed
geometry there), and a place listed ``near`` an object that the arm cannot reach from
there at all. They are warnings, not errors: a base envelope may replace the nominal
pose, and what the arm can do from a pose needs planning to know.

Pure Python like the rest of validation (no PyBullet): bounding boxes of the shapes,
the footprint polygon, and forward kinematics of the URDF's joint origins. The reach
test is conservative: it warns only when even the nearest point of the object's
bounding box (over all its static models) is farther from the arm's first joint than
an upper bound on the arm's reach (the lengths between its joint origins down to the
tip, plus prismatic travel) plus a margin for targets off the object's surface.
"""

from __future__ import annotations

import math
from typing import Any

from tasp_cli.errors import Diagnostic
from tasp_cli.manifest.check_world import _object_box, _rotate
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.manifest.poses import rotation

#: slack (m) for targets off an object's box (a pre-pose, a tool) before warning
REACH_MARGIN = 0.15
#: overlaps shallower than this (m) are touching, not collision
OVERLAP = 0.01
#: the height band (m) in which fixed geometry can collide with the footprint
BODY_BAND = (0.02, 0.9)

Mat = list[list[float]]


def place_warnings(lp: LoadedProblem) -> list[Diagnostic]:
    """Warnings for the places with a nominal base pose (a mobile robot's)."""
    robot = lp.manifest.model.robot
    base = robot.base
    if getattr(base, "kind", None) != "planar":
        return []
    from tasp_cli.manifest.urdf import UrdfError, read_urdf

    try:
        urdf = read_urdf(lp.manifest.resolve(robot.urdf))
    except (UrdfError, OSError):
        return []                       # reported as an error elsewhere
    out: list[Diagnostic] = []
    boxes = {n: b for n, b in _world_boxes(lp).items()}
    fixed = {n for n, o in lp.model.objects.items() if not o.movable and not o.models}
    poly = _footprint(base.footprint)
    for name, place in lp.model.places.items():
        if place.base is None:
            continue
        x, y, yaw = (float(v) for v in place.base)
        here = [(x + math.cos(yaw) * px - math.sin(yaw) * py,
                 y + math.sin(yaw) * px + math.cos(yaw) * py) for px, py in poly]
        hit = sorted(n for n in fixed if n in boxes and _hits(here, boxes[n]))
        if hit:
            out.append(_warn(lp, name, "base-collides", (
                f"the nominal base pose ({x:g}, {y:g}, {yaw:g}) of place '{name}' puts the "
                f"footprint into fixed geometry: {', '.join(hit)} (a step with a base "
                "envelope samples another pose; one without fails there)")))
        for obj in place.near:
            far = _beyond_reach(lp, urdf, (x, y, yaw), boxes.get(str(obj)))
            if far is not None:
                d, reach, group = far
                out.append(_warn(lp, name, "near-out-of-reach", (
                    f"place '{name}' is listed near '{obj}', but from its nominal base pose "
                    f"'{obj}' is at least {d:.2f} m from the '{group}' group's first joint, "
                    f"which reaches at most {reach:.2f} m")))
    return out


def _beyond_reach(lp: LoadedProblem, urdf: Any, pose: tuple[float, float, float],
                  box: Any) -> tuple[float, float, str] | None:
    if box is None:
        return None
    robot = lp.manifest.model.robot
    base_joints = list(robot.base.joints)
    values = dict(zip(base_joints, pose, strict=False))
    best: tuple[float, float, str] | None = None
    for group, spec in robot.groups.items():
        if not spec.tip or not spec.joints:
            continue
        chain = _chain(urdf, spec.tip)
        names = [j.name for j in chain]
        if spec.joints[0] not in names:
            continue
        k = names.index(spec.joints[0])
        root = _position(chain[: k + 1], values)
        reach = sum(math.dist((0, 0, 0), j.xyz) for j in chain[k + 1:])
        reach += sum(j.upper - j.lower for j in chain[k:]
                     if j.type == "prismatic" and math.isfinite(j.upper - j.lower))
        lo, hi = box
        d = math.dist(root, tuple(min(max(root[i], lo[i]), hi[i]) for i in range(3)))
        if d <= reach + REACH_MARGIN:
            return None
        if best is None or d - reach < best[0] - best[1]:
            best = (d, reach, group)
    return best


def _chain(urdf: Any, tip: str) -> list[Any]:
    """The joints from the URDF's root down to ``tip``, in order."""
    by_child = {j.child: j for j in urdf.joints.values()}
    out = []
    link = tip
    while link in by_child:
        j = by_child[link]
        out.append(j)
        link = j.parent
    return out[::-1]


def _position(chain: list[Any], values: dict[str, float]) -> tuple[float, float, float]:
    """Where the last joint's frame is, with the joints above it at ``values``."""
    t = _identity()
    for i, j in enumerate(chain):
        t = _mul(t, _origin(j.xyz, j.rpy))
        if i < len(chain) - 1:
            t = _mul(t, _motion(j, values.get(j.name, 0.0)))
    return (t[0][3], t[1][3], t[2][3])


def _identity() -> Mat:
    return [[1.0 if r == c else 0.0 for c in range(4)] for r in range(4)]


def _mul(a: Mat, b: Mat) -> Mat:
    return [[sum(a[r][k] * b[k][c] for k in range(4)) for c in range(4)] for r in range(4)]


def _rot(axis: tuple[float, float, float], angle: float) -> Mat:
    n = math.sqrt(sum(v * v for v in axis)) or 1.0
    x, y, z = (v / n for v in axis)
    c, s, t = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    return [[t * x * x + c, t * x * y - s * z, t * x * z + s * y, 0.0],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x, 0.0],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c, 0.0],
            [0.0, 0.0, 0.0, 1.0]]


def _origin(xyz: tuple[float, float, float], rpy: tuple[float, float, float]) -> Mat:
    """A URDF joint origin as a 4x4 matrix (the pose resolver's rpy rotation)."""
    r = rotation(rpy)
    return [[*r[0], xyz[0]], [*r[1], xyz[1]], [*r[2], xyz[2]], [0.0, 0.0, 0.0, 1.0]]


def _motion(joint: Any, q: float) -> Mat:
    if joint.type == "prismatic":
        m = _identity()
        for i in range(3):
            m[i][3] = joint.axis[i] * q
        return m
    if joint.type in ("revolute", "continuous"):
        return _rot(joint.axis, q)
    return _identity()


def _world_boxes(lp: LoadedProblem) -> dict[str, tuple[tuple[float, ...], tuple[float, ...]]]:
    """World AABBs of objects placed in the world frame (others are skipped)."""
    out = {}
    for name, obj in lp.model.objects.items():
        box = _object_box(obj)
        pose = obj.pose
        if box is None or str(pose.relative_to) != "world" or pose.frame:
            continue
        lo, hi = box
        rpy = _rpy(pose)
        corners = [_rotate((cx, cy, cz), rpy) for cx in (lo[0], hi[0])
                   for cy in (lo[1], hi[1]) for cz in (lo[2], hi[2])]
        out[name] = (tuple(min(c[i] for c in corners) + pose.xyz[i] for i in range(3)),
                     tuple(max(c[i] for c in corners) + pose.xyz[i] for i in range(3)))
    return out


def _rpy(pose: Any) -> tuple[float, float, float]:
    r = pose.orientation_rpy()
    return (float(r[0]), float(r[1]), float(r[2]))


def _footprint(fp: Any) -> list[tuple[float, float]]:
    """The outline without its navigation padding (the padding is a safety margin for
    the walk, not the body: touching it is no collision)."""
    if fp.box is not None:
        hx, hy = fp.box[0] / 2, fp.box[1] / 2
        return [(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)]
    return [(float(p[0]), float(p[1])) for p in fp.polygon]


def _hits(poly: list[tuple[float, float]], box: Any) -> bool:
    """A convex polygon against a box in the body's height band (separating axes)."""
    lo, hi = box
    if hi[2] <= BODY_BAND[0] or lo[2] >= BODY_BAND[1]:
        return False
    rect = [(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])]
    for shape in (poly, rect):
        for k in range(len(shape)):
            (x0, y0), (x1, y1) = shape[k], shape[(k + 1) % len(shape)]
            ax, ay = y0 - y1, x1 - x0
            a = [ax * px + ay * py for px, py in poly]
            b = [ax * px + ay * py for px, py in rect]
            tol = OVERLAP * math.hypot(ax, ay)
            if max(a) <= min(b) + tol or max(b) <= min(a) + tol:
                return False
    return True


def _warn(lp: LoadedProblem, place: str, code: str, message: str) -> Diagnostic:
    return Diagnostic(lp.doc.location(("places", place, "base")), code, message,
                      severity="warning")
