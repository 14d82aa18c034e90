"""Pictures of a run: a keyframe before and after each step, and a GIF of them all.

Why keyframes and not video: TinyRenderer costs tens of milliseconds a frame on a CPU,
so a run records only what a reader needs (the world before and after each step) and
rendering stays out of timed runs unless ``--record`` asks for it. The camera looks
at the robot from a fixed bearing, so consecutive frames compare.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tasp_cli.world._pb import p

if TYPE_CHECKING:
    from tasp_cli.simulate.physics import PhysicsWorld

#: Camera bearing (deg) and elevation (deg) relative to the robot.
YAW, PITCH = 40.0, -35.0


class Recorder:
    def __init__(self, out: Path, size: tuple[int, int] = (320, 240)) -> None:
        self.out = Path(out)
        self.size = size
        self.frames: list[tuple[str, np.ndarray]] = []

    def frame(self, sim: PhysicsWorld, label: str) -> None:
        w, h = self.size
        cid = sim.client
        lo, hi = _robot_box(sim)
        target = ((lo + hi) / 2).tolist()
        distance = max(1.8, 1.6 * float(np.linalg.norm(hi - lo)))
        view = p.computeViewMatrixFromYawPitchRoll(target, distance, YAW, PITCH, 0.0, 2,
                                                   physicsClientId=cid)
        proj = p.computeProjectionMatrixFOV(55.0, w / h, 0.05, 50.0, physicsClientId=cid)
        img = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER,
                               physicsClientId=cid)
        rgb = np.asarray(img[2], dtype=np.uint8).reshape(h, w, 4)[:, :, :3]
        self.frames.append((label, rgb.copy()))

    def write(self) -> list[str]:
        """PNG per keyframe and ``run.gif``; the paths written."""
        from PIL import Image

        self.out.mkdir(parents=True, exist_ok=True)
        paths = []
        images = []
        for i, (label, rgb) in enumerate(self.frames):
            name = f"{i:03d}_{re.sub(r'[^a-z0-9]+', '_', label.lower()).strip('_')}.png"
            img = Image.fromarray(rgb)
            img.save(self.out / name)
            images.append(img)
            paths.append(str(self.out / name))
        if images:
            gif = self.out / "run.gif"
            images[0].save(gif, save_all=True, append_images=images[1:], duration=500, loop=0)
            paths.append(str(gif))
        return paths


def _robot_box(sim: PhysicsWorld) -> tuple[np.ndarray, np.ndarray]:
    boxes = [p.getAABB(sim.robot, k, physicsClientId=sim.client) for k in sim.rb.geometric]
    return (np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0))
