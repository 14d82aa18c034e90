"""Pictures of a run: a keyframe before and after each step, and a captioned GIF of them.

Why keyframes and not video: TinyRenderer costs tens of milliseconds a 640x480 frame on
a CPU, so a run records only what a reader needs (the world before and after each step)
and rendering stays out of timed runs unless ``--record`` asks for it. Each keyframe is
framed on what its step is about (world/camera.py): the acting robot, the objects the
skill names and its envelope targets, from a bearing with a clear line of sight. A
frame identical to the one kept before it (nothing moved, same view) is dropped;
``keyframes.json`` lists every frame kept, its caption, the camera and the share of
the picture the robot covers, and the frames dropped.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from tasp_cli.world.physics import PhysicsWorld

#: Height of the caption band under each GIF frame (px).
CAPTION_PX = 26


@dataclass
class Keyframe:
    label: str
    caption: str
    rgb: np.ndarray
    robot_share: float
    view: Any


class Recorder:
    def __init__(self, out: Path, size: tuple[int, int] = (640, 480)) -> None:
        self.out = Path(out)
        self.size = size
        self.frames: list[Keyframe] = []
        self.dropped: list[str] = []

    def frame(self, sim: PhysicsWorld, label: str, step: Any = None,
              outcome: str | None = None) -> None:
        from tasp_cli.world.camera import body_box, frame_work, render_view

        w, h = self.size
        cid = sim.client
        named = [sim.objects[a].body for a in (step.args if step is not None else [])
                 if a in sim.objects]
        held = {sim.objects[n].body for n in sim.holds if n in sim.objects}
        targets = [t.world_xyz for t in step.targets] if step is not None else []
        view = frame_work(cid, sim.robot, body_box(cid, sim.robot, sim.rb.geometric), named,
                          targets, held, aspect=w / h)
        rgb, seg = render_view(cid, view, w, h)
        if self.frames and np.array_equal(rgb, self.frames[-1].rgb):
            self.dropped.append(label)
            return
        share = float(np.count_nonzero(seg == sim.robot)) / seg.size
        self.frames.append(Keyframe(label, _caption(label, step, outcome), rgb, share, view))

    def write(self) -> list[str]:
        """PNG per keyframe, ``keyframes.json`` and ``run.gif``; the paths written. An
        earlier recording's files are removed first (check_record_folder allowed only
        those), so no stale frame of a longer run stays behind."""
        from PIL import Image

        from tasp_cli.bundle.target import RECORDING

        self.out.mkdir(parents=True, exist_ok=True)
        for old in self.out.iterdir():
            if old.is_file() and RECORDING.fullmatch(old.name):
                old.unlink()
        paths, index = [], []
        for i, kf in enumerate(self.frames):
            name = f"{i:03d}_{re.sub(r'[^a-z0-9]+', '_', kf.label.lower()).strip('_')}.png"
            Image.fromarray(kf.rgb).save(self.out / name)
            paths.append(str(self.out / name))
            index.append({"file": name, "label": kf.label, "caption": kf.caption,
                          "robot_share": round(kf.robot_share, 4),
                          "eye": [round(x, 3) for x in kf.view.eye],
                          "target": [round(x, 3) for x in kf.view.target],
                          "sight_lines_clear": f"{kf.view.clear}/{kf.view.lines}"})
        meta = self.out / "keyframes.json"
        meta.write_text(json.dumps({"size": list(self.size), "frames": index,
                                    "dropped": self.dropped}, indent=1, sort_keys=True)
                        + "\n")
        paths.append(str(meta))
        if self.frames:
            gif = self.out / "run.gif"
            images = [_captioned(kf.rgb, kf.caption) for kf in self.frames]
            images[0].save(gif, save_all=True, append_images=images[1:], duration=900,
                           loop=0, optimize=True)
            paths.append(str(gif))
        return paths


def _caption(label: str, step: Any, outcome: str | None) -> str:
    if step is None:
        return label
    when = label.rsplit(" ", 1)[-1]
    text = (f"{step.index + 1}. {step.skill}({', '.join(step.args)}) "
            f"[{step.implementation.class_}] - {when}")
    return text + (f": {outcome}" if outcome else "")


def _captioned(rgb: np.ndarray, caption: str) -> Any:
    """The frame with its caption in a band under it."""
    from PIL import Image, ImageDraw, ImageFont

    h, w = rgb.shape[:2]
    img = Image.new("RGB", (w, h + CAPTION_PX), (255, 255, 255))
    img.paste(Image.fromarray(rgb), (0, 0))
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=15)
    draw.text((6, h + 5), caption, fill=(20, 20, 20), font=font)
    return img
