"""Exploration for recording demonstrations (``tasp simulate --explore``).

Why: a run that goes exactly where the plan says teaches only that the skill works
there. To learn where a skill's envelope ends, demonstrations must start around it,
and some must fail; offsetting each target is the cheapest way to get both from the
same simulated skills.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from tasp_cli.simulate.targets import Goal
from tasp_cli.world.transforms import quat_mul

#: offsets drawn for one explored head at most, the first included (:meth:`Exploration.reachable`)
HEAD_DRAWS = 4


class Exploration:
    """``--explore SIGMA``: every tip target and base goal offset by N(0, SIGMA) m per
    axis (and N(0, SIGMA/0.4) rad per rotation axis, the same tie as --perturb), so that
    recorded demonstrations start around the envelope, not only at its centre, and
    include the failures that tell where it ends. The offset goal is held tightly (a
    quarter of the offset's spread) so the motion really goes there."""

    def __init__(self, sigma: float, rng: np.random.Generator,
                 skills: frozenset[str] = frozenset()) -> None:
        self.sigma, self.rot = sigma, sigma / 0.4
        self.rng = rng
        self.skills = skills

    def covers(self, skill: str | None) -> bool:
        """Whether a skill's initiation is explored (every skill when none are named);
        a navigation step is explored when the skill it leads to is."""
        return skill is not None and (not self.skills or skill in self.skills)

    def tip(self, goal: Goal) -> Goal:
        d = self.rng.normal(0.0, 1.0, size=6)
        pos = goal.pose[0] + d[:3] * self.sigma
        rv = d[3:] * self.rot
        angle = float(np.linalg.norm(rv))
        axis = rv / angle if angle > 0 else np.array([1.0, 0.0, 0.0])
        turn = np.array([*(axis * np.sin(angle / 2)), np.cos(angle / 2)])
        quat = quat_mul(turn, goal.pose[1])
        return Goal(goal.group, goal.tool, (pos, quat / np.linalg.norm(quat)),
                    min(goal.tol_xyz, self.sigma / 4), min(goal.tol_rpy, self.rot / 4))

    def reachable(self, goal: Goal, head: Callable[[Goal], Any]) -> tuple[Goal, Any]:
        """An offset of ``goal`` whose head plans (``head(offset).ok``), and that plan;
        up to HEAD_DRAWS offsets, the last one and its failed plan when none does.

        Why: an offset pose inside the object the skill acts on, or out of the arm's
        reach, ends the run before the skill starts, and such a run records nothing;
        drawing again (from the same seeded stream, so a run stays reproducible) makes
        it a demonstration. The skill's own failures are still recorded: only where
        the head cannot go is drawn again."""
        for _ in range(HEAD_DRAWS):
            offset = self.tip(goal)
            plan = head(offset)
            if plan.ok:
                break
        return offset, plan

    def base(self, goal: np.ndarray) -> np.ndarray:
        d = self.rng.normal(0.0, 1.0, size=3)
        out = np.asarray(goal, dtype=float).copy()
        out[:2] += d[:2] * self.sigma
        out[2] = float(np.angle(np.exp(1j * (out[2] + d[2] * self.rot))))
        return out
