"""Occupancy grids for navigation: per-object layers of occupied cells, convex
polygons rasterized into them, and the robot's footprint rasterized per heading.

Why per-object layers: a navigation failure must say *which* objects closed the way
(the closed door d1, not "cell 83, 41"), so each object keeps its own mask and the
union is computed when needed. Rasterization is conservative: a cell is occupied if
the shape overlaps its square at all, and a footprint covers every cell it overlaps,
so a footprint placed at a cell centre that shares no cell with an obstacle does not
touch it. The robot's own collision check stays the final truth on a path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

Mask = NDArray[np.bool_]
_EPS = 1e-7   # shapes that only touch a cell's edge do not occupy it


@dataclass(eq=False)
class OccupancyGrid:
    """Cells of side ``resolution``; cell (i, j) spans x in origin_x + [i, i+1) * res
    and y in origin_y + [j, j+1) * res. Arrays are indexed [i, j] (x first)."""

    origin: tuple[float, float]
    resolution: float
    shape: tuple[int, int]
    layers: dict[str, Mask] = field(default_factory=dict)

    @classmethod
    def covering(cls, lo: ArrayLike, hi: ArrayLike, resolution: float) -> OccupancyGrid:
        """An empty grid covering the box [lo, hi] in x, y, cells aligned to multiples
        of the resolution (so walls on round coordinates fall on cell edges)."""
        if not resolution > 0:
            raise ValueError(f"grid resolution must be positive, got {resolution}")
        lo2, hi2 = np.asarray(lo, float)[:2], np.asarray(hi, float)[:2]
        start = np.floor(lo2 / resolution + 1e-9) * resolution
        n = np.ceil((hi2 - start) / resolution - 1e-9).astype(int)
        return cls((float(start[0]), float(start[1])), float(resolution),
                   (max(1, int(n[0])), max(1, int(n[1]))))

    # ---------------------------------------------------------------- access
    @property
    def occupied(self) -> Mask:
        out = np.zeros(self.shape, dtype=bool)
        for m in self.layers.values():
            out |= m
        return out

    def layer(self, name: str) -> Mask:
        if name not in self.layers:
            self.layers[name] = np.zeros(self.shape, dtype=bool)
        return self.layers[name]

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        return (math.floor((x - self.origin[0]) / self.resolution),
                math.floor((y - self.origin[1]) / self.resolution))

    def center(self, i: ArrayLike, j: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        r = self.resolution
        return (self.origin[0] + (np.asarray(i) + 0.5) * r,
                self.origin[1] + (np.asarray(j) + 0.5) * r)

    def inside(self, i: int, j: int) -> bool:
        return 0 <= i < self.shape[0] and 0 <= j < self.shape[1]

    def owners(self, cells: NDArray[np.int_]) -> list[str]:
        """Names of the layers occupying any of the (k, 2) cells, in layer order."""
        if len(cells) == 0:
            return []
        ii, jj = cells[:, 0], cells[:, 1]
        return [n for n, m in self.layers.items() if m[ii, jj].any()]

    # ------------------------------------------------------------- drawing
    def add_polygon(self, name: str, polygon: ArrayLike) -> None:
        """Mark the cells a convex polygon (k, 2) in world x, y overlaps."""
        poly = np.asarray(polygon, dtype=float)
        lo = np.floor((poly.min(axis=0) - self.origin) / self.resolution).astype(int)
        hi = np.floor((poly.max(axis=0) - self.origin) / self.resolution).astype(int)
        lo = np.maximum(lo, 0)
        hi = np.minimum(hi, np.array(self.shape) - 1)
        if np.any(hi < lo):
            return
        ii, jj = np.meshgrid(np.arange(lo[0], hi[0] + 1), np.arange(lo[1], hi[1] + 1),
                             indexing="ij")
        cx, cy = self.center(ii, jj)
        hit = squares_hit(poly, cx, cy, self.resolution / 2)
        self.layer(name)[ii[hit], jj[hit]] = True


def convex_hull(points: ArrayLike) -> NDArray[np.float64]:
    """Counter-clockwise hull of 2-D points (monotone chain); degenerate input gives
    the distinct extreme points."""
    pts = np.unique(np.round(np.asarray(points, dtype=float), 12), axis=0)
    if len(pts) <= 2:
        return pts
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]

    def cross(o: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    lower: list[NDArray[np.float64]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[NDArray[np.float64]] = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def squares_hit(poly: NDArray[np.float64], cx: NDArray[np.float64], cy: NDArray[np.float64],
                half: float) -> Mask:
    """Which axis-aligned squares (centres cx, cy; half side ``half``) overlap the
    convex polygon, by the separating-axis test (the squares' two axes and the
    polygon's edge normals). Touching is not overlapping."""
    hit = np.ones(np.shape(cx), dtype=bool)
    for axis in (0, 1):                                    # the squares' own axes
        c = cx if axis == 0 else cy
        hit &= (c + half > poly[:, axis].min() + _EPS) & (c - half < poly[:, axis].max() - _EPS)
    if len(poly) >= 3:
        edges = np.roll(poly, -1, axis=0) - poly
        for e in edges:
            n = np.array([-e[1], e[0]])
            norm = np.linalg.norm(n)
            if norm < 1e-12:
                continue
            n /= norm
            proj = poly @ n
            centre = cx * n[0] + cy * n[1]
            r = half * (abs(n[0]) + abs(n[1]))
            hit &= (centre + r > proj.min() + _EPS) & (centre - r < proj.max() - _EPS)
    return hit


def box_polygon(length: float, width: float, padding: float = 0.0) -> NDArray[np.float64]:
    """A footprint box centred on the base origin, grown by ``padding`` on every side."""
    hx, hy = length / 2 + padding, width / 2 + padding
    return np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])


def grow_polygon(polygon: ArrayLike, padding: float) -> NDArray[np.float64]:
    """A convex polygon grown by at least ``padding`` in every direction (the
    Minkowski sum with a square of that half side, which is conservative)."""
    poly = convex_hull(polygon)
    if padding <= 0:
        return poly
    offsets = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * padding
    return convex_hull(np.vstack([poly + o for o in offsets]))


@dataclass(frozen=True, eq=False)
class FootprintKernels:
    """The footprint rasterized at each of ``headings`` evenly spaced yaws: kernel h
    marks the cells (di, dj) the robot covers when its origin is at a cell centre."""

    headings: int
    kernels: tuple[Mask, ...]    # each (2r+1, 2r+1), centre at [r, r]
    radius: int

    def yaw(self, h: int | NDArray[np.int_]) -> NDArray[np.float64]:
        return np.asarray(h) * (2 * math.pi / self.headings)

    def heading_of(self, yaw: float) -> int:
        return round(yaw / (2 * math.pi / self.headings)) % self.headings


def footprint_kernels(polygon: ArrayLike, resolution: float,
                      headings: int) -> FootprintKernels:
    """Rasterize a base-frame footprint polygon at ``headings`` yaws."""
    if headings < 4:
        raise ValueError(f"need at least 4 headings, got {headings}")
    poly = convex_hull(polygon)
    reach = float(np.max(np.linalg.norm(poly, axis=1)))
    r = math.ceil(reach / resolution + 0.5)
    d = np.arange(-r, r + 1)
    di, dj = np.meshgrid(d, d, indexing="ij")
    cx, cy = di * resolution, dj * resolution
    kernels = []
    for h in range(headings):
        a = h * 2 * math.pi / headings
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        kernels.append(squares_hit(poly @ rot.T, cx, cy, resolution / 2))
    return FootprintKernels(headings, tuple(kernels), r)
