"""The dense re-check of a joint path in a world: the independent check that planning
(`tasp inspect`) and execution (`tasp simulate`) both run on trajectories they did not
plan themselves.

Why in world/: it needs only a World and its checker, and both refine/ and simulate/
use it (they do not import each other).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from tasp_cli.world.scene import World

#: Joint-space resolution of the check, rad (or m for prismatic and base joints).
CHECK_STEP = 0.01

Hit = tuple[int, list[str]]


def check_path(world: World, joints: Sequence[str], path: np.ndarray,
               allowed: frozenset[str], ignore: frozenset[str] = frozenset(),
               extra: Callable[[np.ndarray], list[str]] | None = None,
               step: float = CHECK_STEP, grazable: frozenset[str] = frozenset()
               ) -> Hit | None:
    """Walk a joint path densely; the first waypoint index whose following piece
    collides and the names hit, or None. Contacts between the robot side (robot, held
    objects) and ``allowed`` objects are fine; ``ignore`` objects are not checked here
    (``extra`` checks them, given each configuration). A held object may also graze
    the ``grazable`` objects (what the step's objects are mounted on: the wall behind
    the board, the table under the bread); the robot itself may not."""
    robot_side = {world.robot_name, *world.attached()}
    held = set(world.attached())
    pts = np.asarray(path, dtype=float)
    for i in range(len(pts)):
        seq = [pts[i]]
        if i + 1 < len(pts):
            n = max(1, int(np.ceil(np.max(np.abs(pts[i + 1] - pts[i])) / step)))
            seq = [pts[i] + (pts[i + 1] - pts[i]) * t for t in np.arange(n) / n]
        for q in seq:
            world.set_positions(list(joints), q)
            hits = [c for c in world.checker.contacts(ignore)
                    if not ({c.body_a, c.body_b} & allowed
                            and {c.body_a, c.body_b} <= robot_side | allowed)
                    and not (c.body_a in held and c.body_b in grazable)]
            names = sorted({n for c in hits for n in (c.body_a, c.body_b)} - robot_side)
            if hits and not names:
                names = ["itself"]
            if extra is not None:
                names += [n for n in extra(q) if n not in names]
            if names:
                return i, names
    if len(pts):
        world.set_positions(list(joints), pts[-1])
    return None
