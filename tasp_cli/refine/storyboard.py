"""The storyboard: one picture per step of a refined plan, tiled into a PNG.

Made by replaying the bundle's plan (segments and scene events) in a fresh world, so
the picture shows what the bundle says, not what refinement happened to leave behind.
"""

from __future__ import annotations

import io
import math

import numpy as np

from tasp_cli.bundle.format import Plan
from tasp_cli.manifest.load import LoadedProblem


def storyboard_png(lp: LoadedProblem, plan: Plan, *, width: int = 320, height: int = 240,
                   columns: int = 4) -> bytes:
    from PIL import Image, ImageDraw

    from tasp_cli.refine.verify import apply_event
    from tasp_cli.world.render import fitted_camera, render
    from tasp_cli.world.scene import World

    frames: list[tuple[str, np.ndarray]] = []
    with World.from_problem(lp) as w:
        cam = fitted_camera(w)
        frames.append(("start", render(w, width, height, cam)))
        for st in plan.steps:
            for k, seg in enumerate(st.segments):
                if seg.points:
                    w.set_positions(list(seg.joint_names), seg.points[-1].positions)
                for ev in st.events:
                    if ev.after == k:
                        apply_event(w, ev)
            frames.append((f"{st.index + 1}. {st.skill}({', '.join(st.args)})",
                           render(w, width, height, cam)))
    cols = min(columns, len(frames))
    rows = math.ceil(len(frames) / cols)
    sheet = Image.new("RGB", (cols * width, rows * (height + 16)), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for i, (caption, img) in enumerate(frames):
        x, y = (i % cols) * width, (i // cols) * (height + 16)
        sheet.paste(Image.fromarray(img), (x, y + 16))
        draw.text((x + 4, y + 2), caption[:48], fill=(0, 0, 0))
    buf = io.BytesIO()
    sheet.save(buf, format="PNG", optimize=True)
    return buf.getvalue()
