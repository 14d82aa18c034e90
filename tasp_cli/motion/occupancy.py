"""An occupancy grid from the world's own collision geometry, in the robot's height
band.

Why not AABBs: a rotated body's axis-aligned box is much larger than the body, and
the doorway leaves only 15 cm either side of Spot. Each collision shape (box,
cylinder, sphere, convex mesh) is turned into its corner points in the world
(``tasp_cli.world.solids``, read lazily: importing this module loads no PyBullet), the
solid is clipped to the band [z_lo, z_hi] the robot occupies, and the clipped
solid's outline on the floor (the convex hull of the clipped points) is rasterized.
So the floor under the robot is not an obstacle, a shelf above it is not either, and
a board on the wall is one if the robot's arm is at its height.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tasp_cli.motion.grid import OccupancyGrid, convex_hull

Points = NDArray[np.float64]


def band_outline(points: Points, z_lo: float, z_hi: float,
                 min_overlap: float = 1e-4) -> Points | None:
    """The floor outline of (convex hull of ``points``) clipped to z in [z_lo, z_hi],
    or None when the solid overlaps the band by less than ``min_overlap`` (a floor
    whose top touches the band's bottom is not an obstacle)."""
    z = points[:, 2]
    if z.max() < z_lo + min_overlap or z.min() > z_hi - min_overlap:
        return None
    keep = [points[(z >= z_lo) & (z <= z_hi), :2]]
    a_idx, b_idx = np.triu_indices(len(points), k=1)
    a, b = points[a_idx], points[b_idx]
    for plane in (z_lo, z_hi):
        da, db = a[:, 2] - plane, b[:, 2] - plane
        cross = (da * db) < 0
        if cross.any():
            t = da[cross] / (da[cross] - db[cross])
            keep.append(a[cross, :2] + t[:, None] * (b[cross, :2] - a[cross, :2]))
    pts = np.vstack(keep)
    return convex_hull(pts) if len(pts) else None


#: What lies no higher than this above the bottom of the robot is floor: the world
#: allows the base links to touch objects below them within the same margin.
FLOOR_MARGIN = 0.02


def robot_band(world: Any) -> tuple[float, float]:
    """z range of the robot's collision geometry (and of what it holds) as posed now,
    its bottom raised by FLOOR_MARGIN (the floor, padded, touches the feet)."""
    from tasp_cli.world.solids import z_range

    lo, hi = z_range([world.robot, *(world.body_of(n) for n in world.attached())],
                     world.client)
    if not math.isfinite(lo):
        raise ValueError("the robot has no collision geometry")
    return lo + FLOOR_MARGIN, hi


def world_occupancy(world: Any, *, resolution: float = 0.05,
                    band: tuple[float, float] | None = None,
                    exclude: Collection[str] = (),
                    window: tuple[ArrayLike, ArrayLike] | None = None) -> OccupancyGrid:
    """The grid over the world's objects (not the robot, nor what it holds, nor
    ``exclude``), one layer per object, for the robot's height band by default.

    ``window`` (x, y lo and hi) limits the grid to that part of the world, and the
    objects drawn to those that reach into it: a walk between two places in a large
    world need not pay for the whole floor. Cells stay aligned to multiples of the
    resolution, so a windowed grid is a sub-grid of the whole one."""
    z_lo, z_hi = band if band is not None else robot_band(world)
    held = set(world.attached())
    names = [n for n in world.object_names() if n not in held and n not in exclude]
    if not names:
        raise ValueError("the world has no objects to build a grid from")
    boxes = {n: world.aabb(n) for n in names}
    lo = np.min([np.asarray(b[0], dtype=float) for b in boxes.values()], axis=0)[:2]
    hi = np.max([np.asarray(b[1], dtype=float) for b in boxes.values()], axis=0)[:2]
    if window is not None:
        lo = np.maximum(lo, np.asarray(window[0], dtype=float)[:2])
        hi = np.minimum(hi, np.asarray(window[1], dtype=float)[:2])
        if np.any(hi <= lo):
            raise ValueError("the navigation window lies outside the world")
        names = [n for n in names
                 if np.all(np.asarray(boxes[n][0], dtype=float)[:2] <= hi)
                 and np.all(np.asarray(boxes[n][1], dtype=float)[:2] >= lo)]
    from tasp_cli.world.solids import body_solids

    grid = OccupancyGrid.covering(lo, hi, resolution)
    for n in names:
        for pts in body_solids(world.body_of(n), world.client):
            outline = band_outline(pts, z_lo, z_hi)
            if outline is not None and len(outline) >= 1:
                grid.add_polygon(n, outline)
    return grid
