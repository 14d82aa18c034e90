"""Pictures of a world with PyBullet's TinyRenderer (CPU, no display needed).

Why a fitted camera: scenes differ in size (two rooms, a tabletop), so the default view
looks at the centre of everything in the world from above and behind, far enough to
see it all. Rendering costs ~75 ms a 640x480 frame here (NOTES-deps): it is opt-in
and stays out of timed runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tasp_cli.world._pb import p
from tasp_cli.world.scene import World


@dataclass(frozen=True)
class Camera:
    target: tuple[float, float, float]
    distance: float
    yaw: float = 35.0          # degrees, about +z
    pitch: float = -50.0       # degrees; negative looks down
    fov: float = 50.0


def fitted_camera(world: World, *, ignore: tuple[str, ...] = ("floor",)) -> Camera:
    """Look at the middle of the objects (and the robot) from far enough to see them."""
    boxes = [world.aabb(n) for n in world.object_names() if n not in ignore]
    boxes.append(world.aabb(world.robot_name))
    lo = np.min([b[0] for b in boxes], axis=0)
    hi = np.max([b[1] for b in boxes], axis=0)
    centre = (lo + hi) / 2.0
    radius = float(np.linalg.norm(hi - lo)) / 2.0
    dist = radius / math.tan(math.radians(50.0) / 2.0) * 0.9
    return Camera((float(centre[0]), float(centre[1]), float(lo[2])), max(dist, 1.0))


def render(world: World, width: int = 320, height: int = 240,
           camera: Camera | None = None) -> np.ndarray:
    """An RGB image (height, width, 3) of the world as it is now."""
    cam = camera or fitted_camera(world)
    view = p.computeViewMatrixFromYawPitchRoll(cam.target, cam.distance, cam.yaw, cam.pitch,
                                               0.0, 2, physicsClientId=world.client)
    proj = p.computeProjectionMatrixFOV(cam.fov, width / height, 0.05, 100.0,
                                        physicsClientId=world.client)
    _, _, rgba, _, _ = p.getCameraImage(width, height, view, proj,
                                        renderer=p.ER_TINY_RENDERER,
                                        physicsClientId=world.client)
    img = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)
    return img[:, :, :3].copy()
