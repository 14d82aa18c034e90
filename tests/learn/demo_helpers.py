"""Synthetic demonstrations with a known envelope, for the fit's tests.

A skill works on object ``b1`` (placed anywhere on the floor): it succeeds when the
tip starts near a pose fixed in b1's frame, with the base in a box in front of b1,
and moves the tip by a fixed displacement. An unrelated object, also named by a
parameter, stands elsewhere: the fit must find that b1 is the frame that matters.
"""

from __future__ import annotations

import math

import numpy as np

from tasp_cli.demos.format import Demonstration
from tasp_cli.world.transforms import compose, pose_from, yaw_quat

TARGET = ((-0.1, 0.0, 0.05), (0.0, 0.0, math.pi))      # tip in b1's frame
MOVE = (0.0, 0.3, 0.0)                                  # tip displacement in its frame
BASE = ((-0.8, -0.6), (-0.1, 0.1), (-0.1, 0.1))         # base x, y, yaw in b1's frame


def _rec(pose, **kw):
    return {"xyz": [float(v) for v in pose[0]], "quat": [float(v) for v in pose[1]], **kw}


def demo(rng: np.random.Generator, *, success: bool = True, offset=(0.0, 0.0, 0.0),
         noise: float = 0.004, rot: float = 0.02, skill: str = "Push",
         args: dict[str, str] | None = None, held_tool: bool = False) -> Demonstration:
    b1 = (np.array([*rng.uniform(-2, 2, 2), 0.0]), yaw_quat(float(rng.uniform(-3, 3))))
    c1 = (np.array([*rng.uniform(-2, 2, 2), 0.0]), yaw_quat(float(rng.uniform(-3, 3))))
    rel = pose_from(np.array(TARGET[0]) + rng.normal(0, noise, 3) + np.array(offset),
                    np.array(TARGET[1]) + rng.normal(0, rot, 3))
    tip = compose(b1, rel)
    end = compose(tip, pose_from(np.array(MOVE) + rng.normal(0, noise / 2, 3)))
    u = [rng.uniform(lo, hi) for lo, hi in BASE]
    base = compose(b1, (np.array([u[0], u[1], 0.0]), yaw_quat(u[2])))
    bx, by = float(base[0][0]), float(base[0][1])
    byaw = math.atan2(2 * base[1][3] * base[1][2], 1 - 2 * base[1][2] ** 2)
    frames = [_rec(compose(b1, pose_from((0.0, 0.2, 0.3))), name="top")]
    objects = [_rec(b1, name="b1", frames=frames), _rec(c1, name="c1")]
    sweep = [{"t": 0.05 * k, "tips": [_rec(compose(tip, pose_from(np.array(MOVE) * k / 10)),
                                           group="arm")]} for k in range(11)]
    return Demonstration.model_validate({
        "skill": skill, "args": args or {"box": "b1", "other": "c1", "at": "p1"},
        "success": success, "start": {"base": [bx, by, byaw], "tips": [_rec(tip, group="arm")],
                                      "objects": objects},
        "end": {"base": [bx, by, byaw], "tips": [_rec(end, group="arm")], "objects": objects},
        "sweep": sweep, "source": {"synthetic": 1}})


def demos(n_ok: int, n_bad: int, seed: int = 0) -> list[Demonstration]:
    """Successes around the target; failures 2-4 cm off to one side (+y)."""
    rng = np.random.default_rng(seed)
    out = [demo(rng) for _ in range(n_ok)]
    out += [demo(rng, success=False, offset=(0.0, float(rng.uniform(0.008, 0.03)), 0.0))
            for _ in range(n_bad)]
    return out
