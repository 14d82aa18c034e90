"""Planning a force-controlled wipe's strokes before the tool touches the surface.

The sweep pattern (boustrophedon rows over the surface, inset by the tool's footprint)
and the strokes that cover it: each row becomes one or more strokes, each on the IK
branch that reaches the longest stretch of it, with the base stepped sideways or
closer for what no branch reaches from where it stands. Mixed into the wiper of
``tasp_cli.skills.force_control``, which executes the strokes under force control.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from tasp_cli.world.transforms import compose, invert, quat_to_matrix

if TYPE_CHECKING:
    from tasp_cli.skills.protocol import SkillContext

#: Largest joint step between consecutive points 1 cm apart, rad (more: a new branch).
JUMP = 0.3
#: How much closer to the surface the base may step for what the arm cannot reach, m.
STEP_IN = 0.1
#: Spacing of the reachability check when planning strokes, m.
PLAN_STEP = 0.04

Point = tuple[float, float]


@dataclass
class Stroke:
    """A stretch of one row on one IK branch; ``joined``: reached from the previous
    stroke without leaving the surface."""

    points: list[Point]
    seeds: list[np.ndarray]
    joined: bool = False
    base: np.ndarray | None = None       # where the planar base stands for it


class StrokePlanner:
    """The stroke planning of a wiper (its attributes are the wiper's)."""

    ctx: Any
    pattern: list[Point]
    known: list[np.ndarray]
    loop: Any
    base0: np.ndarray | None
    plan_base: np.ndarray | None
    start: Any
    surface: Any
    along: np.ndarray
    step: float

    if TYPE_CHECKING:
        def plane(self, pose: Any) -> Point: ...
        def ik(self, pt: Point, depth: float, seed: np.ndarray) -> np.ndarray | None: ...
        def track(self, points: list[Point], q: np.ndarray, depth: float = 0.0,
                  jump: float = JUMP) -> list[np.ndarray]: ...

    # ------------------------------------------------------------------ planning
    def plan(self) -> list[Stroke]:
        """Strokes from where the base stands; then, for what they leave out, strokes
        from the base stepped sideways along the surface (towards the gap)."""
        strokes: list[Stroke] = []
        gaps: list[list[Point]] = []
        for r in range(0, len(self.pattern), 2):
            coarse = densify([self.pattern[r], self.pattern[r + 1]], PLAN_STEP)
            got = self._row(coarse, strokes)
            gaps += uncovered(coarse, got)
        if self.base0 is None:
            return strokes
        start_y = self.plane(self.start)[0]
        normal = quat_to_matrix(self.surface[1])[:2, 0]     # out of the surface
        for gap in gaps:
            shift = 0.5 * (gap[0][0] + gap[-1][0]) - start_y
            # sideways towards the gap, then also a step closer (within the envelope's
            # base region the planner allowed, it is the arm's reach that is short)
            for along, closer in ((1.0, 0.0), (0.6, 0.0), (1.0, STEP_IN), (0.5, STEP_IN),
                                  (0.0, STEP_IN)):
                offset = self.along * along * shift - normal * closer
                if float(np.linalg.norm(offset)) < 0.05:
                    continue
                self.plan_base = self.base0 + np.array([*offset, 0.0])
                if self._row(gap, strokes):
                    break
            self.plan_base = None
        return strokes

    def _row(self, coarse: list[Point], strokes: list[Stroke]) -> list[tuple[Point, Point]]:
        """Append the strokes a row (or a gap) gets from the base at ``plan_base``; the
        stretches they cover."""
        covered: list[tuple[Point, Point]] = []
        base = None if self.plan_base is None else self.plan_base.copy()
        for (a, b), q_a in self._runs(coarse):
            fine = densify([a, b], self.step)
            seeds = self.track(fine, q_a)
            if len(seeds) < 2:
                continue
            fine = fine[:len(seeds)]
            joined = False
            if strokes and same_base(strokes[-1].base, base):
                link = densify([strokes[-1].points[-1], fine[0]], self.step)[1:]
                got = self.track(link, strokes[-1].seeds[-1])
                joined = len(got) == len(link) and float(np.max(np.abs(
                    got[-1] - seeds[0]))) <= JUMP
            strokes.append(Stroke(fine, seeds, joined, base))
            self.known += [seeds[-1], seeds[0]]
            covered.append((fine[0], fine[-1]))
        return covered

    def _candidates(self) -> list[np.ndarray]:
        q = self.known[-1] if self.known else self.loop.q
        rng = self.ctx.rng
        return [q, *reversed(self.known[:-1]), *(q + rng.normal(0.0, 1.5, len(q))
                                                   for _ in range(4))]

    def _runs(self, coarse: list[Point]) -> list[tuple[tuple[Point, Point], np.ndarray]]:
        """Runs covering as much of a row as the arm reaches, in the row's order: the
        longest, then the longest of what is left on either side of it."""
        if len(coarse) < 2:
            return []
        run = self._longest_run(coarse)
        if run is None:
            return []
        i, j = coarse.index(run[0][0]), coarse.index(run[0][1])
        return [*self._runs(coarse[:max(0, i - 1)]), run, *self._runs(coarse[j + 2:])]

    def _longest_run(self, coarse: list[Point]
                     ) -> tuple[tuple[Point, Point], np.ndarray] | None:
        jump = JUMP * PLAN_STEP / 0.01
        best: tuple[int, int, np.ndarray] | None = None
        for seed in self._candidates():
            start, q_start, q = -1, seed, None
            for i, pt in enumerate(coarse):
                sol = self.ik(pt, 0.0, seed if q is None else q)
                if sol is not None and q is not None and float(np.max(np.abs(sol - q))) > jump:
                    sol = None
                if sol is None:
                    q = None
                    continue
                if q is None:
                    start, q_start = i, sol
                q = sol
                if best is None or i - start > best[1] - best[0]:
                    best = (start, i, q_start)
            if best is not None and best[1] - best[0] == len(coarse) - 1:
                break
        if best is None or best[1] == best[0]:
            return None
        return (coarse[best[0]], coarse[best[1]]), best[2]


def same_base(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return bool(np.allclose(a, b, atol=1e-6))


def uncovered(coarse: list[Point], covered: list[tuple[Point, Point]]) -> list[list[Point]]:
    """The stretches of a row's points no stroke covers (at least two points long)."""
    def inside(pt: Point) -> bool:
        for a, b in covered:
            lo, hi = sorted((a[0], b[0]))
            if lo - 1e-6 <= pt[0] <= hi + 1e-6 and abs(pt[1] - a[1]) < 1e-6:
                return True
        return False

    out: list[list[Point]] = []
    run: list[Point] = []
    for pt in coarse:
        if inside(pt):
            if len(run) >= 2:
                out.append(run)
            run = []
        else:
            run.append(pt)
    if len(run) >= 2:
        out.append(run)
    return out


def footprint(ctx: SkillContext, tool: tuple[str, str], surface: Any, start: Any
               ) -> np.ndarray:
    """The tool object's extent along the surface's x, y, z at the start pose."""
    lo, hi = ctx.extent(tool[0])
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    obj = ctx.object_pose(tool[0])
    frame = ctx.frame_pose(tool[0], tool[1])
    at = compose(start, compose(invert(frame), obj))   # the object, its frame at start
    world = corners @ quat_to_matrix(at[1]).T + at[0]
    local = (world - surface[0]) @ quat_to_matrix(surface[1])
    return local.max(axis=0) - local.min(axis=0)


def rows_for(size: np.ndarray, foot: np.ndarray, at_least: int) -> tuple[int, bool]:
    """(rows, sweep along y) needing the fewest rows, overlapping by 20 %."""
    def need(across: float, width: float) -> int:
        return max(1, math.ceil((across - width) / (0.8 * width)) + 1) if width < across else 1

    by_y = need(float(size[2]), float(foot[2]))
    by_z = need(float(size[1]), float(foot[1]))
    horizontal = by_y <= by_z
    return max(at_least, by_y if horizontal else by_z), horizontal


def pattern(lo: np.ndarray, hi: np.ndarray, foot: np.ndarray, rows: int,
             horizontal: bool) -> list[Point]:
    """Row end points in the surface's (y, z), the tool inset by half its footprint."""
    ylo, yhi = lo[1] + foot[1] / 2, hi[1] - foot[1] / 2
    zlo, zhi = lo[2] + foot[2] / 2, hi[2] - foot[2] / 2
    out: list[Point] = []
    for r in range(rows):
        t = r / (rows - 1) if rows > 1 else 0.5
        if horizontal:
            z = float(zhi - t * (zhi - zlo))
            ends = [(float(yhi), z), (float(ylo), z)]
        else:
            y = float(yhi - t * (yhi - ylo))
            ends = [(y, float(zhi)), (y, float(zlo))]
        out += ends if r % 2 == 0 else ends[::-1]
    return out


def densify(points: list[Point], step: float) -> list[Point]:
    out = [points[0]]
    for a, b in itertools.pairwise(points):
        n = max(1, math.ceil(math.dist(a, b) / step))
        out += [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)
                for k in range(1, n + 1)]
    return out
