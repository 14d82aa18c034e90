"""The storyboard: one picture per step of a refined plan, tiled into a PNG.

Made by replaying the bundle's plan (segments and scene events) in a fresh world, so
the picture shows what the bundle says, not what refinement happened to leave behind.
Each picture is framed on its step (world/camera.py): the robot, the objects the step
names and its targets, from a bearing with a clear line of sight, so the robot fills
the picture instead of being a speck in the whole scene.
"""

from __future__ import annotations

import io
import math
from typing import Any

import numpy as np

from tasp_cli.bundle.format import Plan, Step
from tasp_cli.manifest.load import LoadedProblem


def storyboard_png(lp: LoadedProblem, plan: Plan, *, width: int = 320, height: int = 240,
                   columns: int = 4) -> bytes:
    from PIL import Image, ImageDraw

    from tasp_cli.world.scene import World

    frames: list[tuple[str, np.ndarray]] = []
    with World.from_problem(lp) as w:
        if plan.steps:
            frames.append(("start", _picture(w, plan.steps[0], width, height)))
        for st in plan.steps:
            for k, seg in enumerate(st.segments):
                if seg.points:
                    w.set_positions(list(seg.joint_names), seg.points[-1].positions)
                for ev in st.events:
                    if ev.after == k:
                        w.apply_event(ev)
            frames.append((f"{st.index + 1}. {st.skill}({', '.join(st.args)})",
                           _picture(w, st, width, height)))
    cols = max(1, min(columns, len(frames)))
    rows = max(1, math.ceil(len(frames) / cols))
    sheet = Image.new("RGB", (cols * width, rows * (height + 16)), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for i, (caption, img) in enumerate(frames):
        x, y = (i % cols) * width, (i // cols) * (height + 16)
        sheet.paste(Image.fromarray(img), (x, y + 16))
        draw.text((x + 4, y + 2), caption[:48], fill=(0, 0, 0))
    buf = io.BytesIO()
    sheet.save(buf, format="PNG", optimize=True)
    return buf.getvalue()


def _picture(w: Any, st: Step, width: int, height: int) -> np.ndarray:
    """The world now, framed on step ``st``'s robot, objects and targets."""
    from tasp_cli.world.camera import frame_work, render_view

    objects = set(w.object_names())
    named = [w.body_of(a) for a in st.args if a in objects]
    view = frame_work(w.client, w.robot, w.aabb(w.robot_name), named,
                      [t.world_xyz for t in st.targets], set(w.held_bodies()),
                      aspect=width / height)
    return render_view(w.client, view, width, height)[0]
