"""What tools leave on surfaces: a grid of covered cells per touched face.

Why in the simulator and not in the skills: whether the board is clean or the bread
buttered is a fact about the world, decided by an attribute classifier from the
world's state. The skill says *when* its tool works the surface (the eraser pressed
within its force band, the knife on the bread); the cells are marked here from the
true geometry: a cell of the surface's face is covered when its centre lies under a
shape of the tool object that touches the face (its near side within ``reach`` of
the face plane, penetration included).

The face is the one of the surface object's bounding box (in its own frame) that
the tool is on, chosen at the first touch.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tasp_cli.world.transforms import PoseT, compose, invert, pose_from, quat_to_matrix

#: The near side of a tool shape within this of the face counts as touching, m.
REACH = 0.004


def shape_corners(shape: Any) -> np.ndarray:
    """Corners of a shape's bounding box in its object's frame (8, 3)."""
    if hasattr(shape, "box"):
        h = np.asarray(shape.box, dtype=float) / 2
    elif hasattr(shape, "cylinder"):
        r, hl = shape.cylinder.radius, shape.cylinder.length / 2
        h = np.array([r, r, hl])
    else:
        r = float(getattr(shape, "sphere", 0.02))
        h = np.array([r, r, r])
    c = np.array([[sx * h[0], sy * h[1], sz * h[2]] for sx in (-1, 1) for sy in (-1, 1)
                  for sz in (-1, 1)])
    pose = pose_from(shape.xyz, shape.rpy)
    return c @ quat_to_matrix(pose[1]).T + pose[0]


def shapes_of(spec: Any) -> list[Any]:
    if spec.shape is not None:
        return [spec.shape]
    if spec.shapes is not None:
        return list(spec.shapes)
    return [s for m in (spec.models or {}).values() for s in m.shapes][:1]


@dataclass
class Grid:
    """Cells over one face of a surface object, in that object's frame."""

    axis: int                        # the face's normal axis (0, 1, 2)
    sign: float                      # +1 or -1: which side
    level: float                     # the face plane's coordinate along the axis
    lo: np.ndarray                   # (2,) lower corner in the two in-plane axes
    cell: float
    covered: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), dtype=bool))

    @property
    def plane_axes(self) -> tuple[int, int]:
        a, b = (i for i in range(3) if i != self.axis)
        return a, b

    def centres(self) -> np.ndarray:
        nx, ny = self.covered.shape
        xs = self.lo[0] + (np.arange(nx) + 0.5) * self.cell
        ys = self.lo[1] + (np.arange(ny) + 0.5) * self.cell
        return np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1)

    @property
    def fraction(self) -> float:
        return float(self.covered.mean()) if self.covered.size else 0.0


def make_grid(surface_spec: Any, tool_corners: np.ndarray, cell: float) -> Grid:
    """The grid over the face of the surface's bounding box the tool is on: the face
    whose outer half-space holds the tool best (the largest lowest height above it)."""
    pts = np.vstack([shape_corners(s) for s in shapes_of(surface_spec)])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    best = max(((axis, sign) for axis in range(3) for sign in (1.0, -1.0)),
               key=lambda f: float(((tool_corners[:, f[0]] - (hi if f[1] > 0 else lo)[f[0]])
                                    * f[1]).min()))
    axis, sign = best
    level = float(hi[axis] if sign > 0 else lo[axis])
    a, b = (i for i in range(3) if i != axis)
    size = np.array([hi[a] - lo[a], hi[b] - lo[b]])
    counts = np.maximum(1, np.round(size / cell).astype(int))
    g = Grid(axis, sign, level, np.array([lo[a], lo[b]]), float(np.min(size / counts)))
    g.covered = np.zeros(tuple(counts), dtype=bool)
    return g


class Coverage:
    """Covered cells per surface object of one run."""

    def __init__(self) -> None:
        self.grids: dict[str, Grid] = {}

    def fraction(self, surface: str) -> float:
        g = self.grids.get(surface)
        return g.fraction if g is not None else 0.0

    def mark(self, surface: str, surface_spec: Any, surface_pose: PoseT, tool_spec: Any,
             tool_pose: PoseT, cell: float = 0.02) -> float:
        """Mark the cells under the tool's touching shapes; the new covered fraction."""
        to_local = compose(invert(surface_pose), tool_pose)
        rot = quat_to_matrix(to_local[1])
        shapes = [shape_corners(s) @ rot.T + to_local[0] for s in shapes_of(tool_spec)]
        g = self.grids.get(surface)
        if g is None:
            g = self.grids[surface] = make_grid(surface_spec, np.vstack(shapes), cell)
        a, b = g.plane_axes
        centres = g.centres()
        for corners in shapes:
            height = (corners[:, g.axis] - g.level) * g.sign
            if float(height.min()) > REACH:
                continue
            # the shape's corners on the face (pressed into it, or within REACH of it):
            # a tilted pad pressed flat enough still covers its whole face
            near = corners[height <= max(REACH, float(height.min()) + REACH)]
            poly = near[:, [a, b]]
            if len(poly) < 3:
                continue
            g.covered |= _inside(poly, centres)
        return g.fraction


def _inside(points: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Which query points (..., 2) lie in the convex hull of ``points`` (N, 2)."""
    hull = _hull(points)
    if len(hull) < 3:
        return np.zeros(query.shape[:-1], dtype=bool)
    inside = np.ones(query.shape[:-1], dtype=bool)
    for i in range(len(hull)):
        p0, p1 = hull[i], hull[(i + 1) % len(hull)]
        edge = p1 - p0
        cross = edge[0] * (query[..., 1] - p0[1]) - edge[1] * (query[..., 0] - p0[0])
        inside &= cross >= -1e-9
    return inside


def _hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (monotone chain)."""
    pts = sorted({(round(float(x), 9), round(float(y), 9)) for x, y in points})
    if len(pts) < 3:
        return np.array(pts)

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for pt in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], pt) <= 0:
            lower.pop()
        lower.append(pt)
    upper: list[tuple[float, float]] = []
    for pt in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], pt) <= 0:
            upper.pop()
        upper.append(pt)
    return np.array(lower[:-1] + upper[:-1])
