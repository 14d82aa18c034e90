"""Occupancy from a ROS ``map_server`` map: ``map.yaml`` plus its PGM/PNG image.

Why: a robot that already has a map of the building (from SLAM) should not need
the building modelled as boxes; GoTo then plans on the map, as the paper's did.
The format is ROS's: ``image`` (relative to the YAML), ``resolution`` (m/pixel),
``origin`` [x, y, yaw] of the lower-left pixel, ``negate``, ``occupied_thresh``,
``free_thresh``; row 0 of the image is the top (largest y).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tasp_cli.motion.grid import OccupancyGrid


class MapFileError(ValueError):
    """A map.yaml or its image that cannot be read; the message names the file."""


def read_ros_map(path: str | Path, *, unknown_occupied: bool = True) -> OccupancyGrid:
    """The map as a grid with the layers ``map`` (occupied pixels) and, when
    ``unknown_occupied``, ``unknown`` (neither free nor occupied: not known to be
    safe). Only maps with origin yaw 0 are supported (map_server ignores it too)."""
    from PIL import Image
    from ruamel.yaml import YAML

    path = Path(path)
    try:
        meta = YAML(typ="safe").load(path.read_text())
    except (OSError, ValueError) as exc:
        raise MapFileError(f"{path}: cannot read the map file: {exc}") from exc
    if not isinstance(meta, dict):
        raise MapFileError(f"{path}: expected a mapping with image, resolution, origin")
    missing = [k for k in ("image", "resolution", "origin") if k not in meta]
    if missing:
        raise MapFileError(f"{path}: missing {', '.join(missing)}")
    res = float(meta["resolution"])
    origin = [float(v) for v in meta["origin"]]
    if res <= 0 or len(origin) != 3:
        raise MapFileError(f"{path}: resolution must be positive and origin [x, y, yaw]")
    if abs(origin[2]) > 1e-9:
        raise MapFileError(f"{path}: a rotated map origin (yaw {origin[2]}) is not supported")
    negate = bool(int(meta.get("negate", 0)))
    occ_t = float(meta.get("occupied_thresh", 0.65))
    free_t = float(meta.get("free_thresh", 0.196))
    image = (path.parent / str(meta["image"])).resolve()
    try:
        with Image.open(image) as im:
            pix = np.asarray(im.convert("L"), dtype=float) / 255.0
    except OSError as exc:
        raise MapFileError(f"{path}: cannot read the image {image}: {exc}") from exc
    occ = pix if negate else 1.0 - pix          # probability that a pixel is occupied
    cells = np.flipud(occ).T                    # [i, j] with i along x, j along y
    grid = OccupancyGrid((origin[0], origin[1]), res, (cells.shape[0], cells.shape[1]))
    grid.layers["map"] = cells > occ_t
    if unknown_occupied:
        grid.layers["unknown"] = (cells >= free_t) & (cells <= occ_t)
    return grid
