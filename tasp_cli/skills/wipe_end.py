"""How the force-controlled wipe ends: the tool moved to where its termination
envelope says the skill ends, over its point on the surface and then off the face as
far as the envelope has it in front.

Why apart from ``force_control``: ending is one decision with its own reasons (a
tilted start puts the end in front of the face; an end the arm cannot reach from
where the base stands needs a relocation), read on its own; it uses the wiper's
tracking, IK and relocation as they are.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tasp_cli.skills.wipe_plan import Point, densify
from tasp_cli.world.transforms import compose, invert

if TYPE_CHECKING:
    from tasp_cli.skills.force_control import _Wiper as Wiper

#: Farthest in front of the face the tool lifts to end where its termination is, m.
END_LIFT = 0.05


def finish(wiper: Wiper, here: Point) -> str:
    """Leave the tool where the termination envelope says the skill ends (the base
    back where it started): over its point on the surface, then off the surface as
    far as the envelope has it in front of the face."""
    why = _to_end(wiper, here)
    if not why:
        _off_surface(wiper)
    return why

def _off_surface(wiper: Wiper) -> None:
    """The termination is given from where the tool started, so a start tilted
    against the surface as perceived puts an end 40 cm along the tool's axis a
    centimetre or two in front of the face (Spot 3 cm seed 19: 2.2 cm, where the
    envelope allows 2): the tool lifts to it in a straight line. An end behind the
    face, or one the arm cannot reach, leaves the tool on the face, and the
    termination check says how far it is."""
    end = wiper.ctx.termination
    if end is None:
        return
    off = float(compose(invert(wiper.surface), end)[0][0]) - wiper.face
    if 0.0 < off <= END_LIFT:
        wiper.ctx.move_tool(wiper.group, (end[0], wiper.start[1]), tool=wiper.tool)

def _to_end(wiper: Wiper, here: Point) -> str:
    path = densify([here, wiper.end], wiper.step)
    got = wiper.track(path, wiper.loop.q, 0.0)
    stepped = wiper.base0 is not None and not np.allclose(
        wiper.ctx.positions(wiper.base_joints), wiper.base0, atol=1e-6)
    if len(got) == len(path) and not stepped:
        wiper.loop.depth = 0.0
        for pt, s in zip(path, got, strict=True):
            if why := wiper.go(pt, s):
                return why
        return ""
    wiper.plan_base = wiper.base0
    ends = [q for q in (wiper.ik(wiper.end, 0.0, seed) for seed in wiper._candidates())
            if q is not None]
    wiper.plan_base = None
    for q_end in ends:
        if not wiper.relocate(here, wiper.end, q_end, 0.0, wiper.base0 if stepped else None):
            return ""
    return "the arm cannot reach the end of the skill's envelope"
