"""Learn one skill's envelope from its demonstrations, and say how well it fits.

The demonstrations are split once (seeded) into a training share, which the fit
sees, and a held-out share, on which the report counts the successes that start
inside the learned initiation and the failures that start outside it.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tasp_cli.demos.format import Demonstration
from tasp_cli.learn import fit as ft
from tasp_cli.learn import frames as fr


@dataclass(frozen=True)
class LearnSettings:
    #: share of the successful starts the initiation must hold
    coverage: float = 0.95
    #: share of the successful ends the termination tolerance must hold (checked after
    #: every execution, so a tight one fails good runs: docs/demonstrations.md)
    termination_coverage: float = 0.99
    #: share of demonstrations held out of the fit to measure it
    holdout: float = 0.2
    #: padding around the swept positions, m. Demonstrations record points (tip and held
    #: object origins), not the hand's volume; refinement's overlap check shrinks a sweep
    #: box by 1 cm, so a 1 cm pad makes it check the points' own box. More pad reserves
    #: room for the hand, but also reaches through the surface a contact skill presses on
    sweep_margin: float = 0.01
    #: the smallest tolerances written (m, rad): about what IK converges to, so that a
    #: skill demonstrated from one pose only still gets a target the planner can reach
    min_tol: tuple[float, float] = (0.002, 0.02)
    seed: int = 0


@dataclass
class Figures:
    """How the learned initiation classifies a set of demonstrations."""

    successes: int = 0
    successes_inside: int = 0
    failures: int = 0
    failures_outside: int = 0

    def to_json(self) -> dict[str, Any]:
        def share(a: int, b: int) -> float | None:
            return round(a / b, 4) if b else None

        return {"successes": self.successes, "failures": self.failures,
                "successes_inside": share(self.successes_inside, self.successes),
                "failures_outside": share(self.failures_outside, self.failures)}


@dataclass
class Learned:
    skill: str
    fit: ft.EnvelopeFit
    demos: int
    train: Figures = field(default_factory=Figures)
    held_out: Figures = field(default_factory=Figures)


def split(demos: list[Demonstration], holdout: float, seed: int
          ) -> tuple[list[Demonstration], list[Demonstration]]:
    """A seeded split, stratified by outcome so both shares see failures."""
    rng = np.random.default_rng(seed)
    train: list[Demonstration] = []
    held: list[Demonstration] = []
    for label in (True, False):
        group = [d for d in demos if d.success is label]
        order = rng.permutation(len(group))
        k = math.floor(holdout * len(group)) if len(group) >= 5 else 0
        held += [group[i] for i in order[:k]]
        train += [group[i] for i in order[k:]]
    return train, held


def _tip(ok: list[Demonstration], params: list[str], groups: list[str], s: LearnSettings,
         level: float) -> ft.TipFit | None:
    effs, refs = fr.candidates(ok, params, groups)
    best: ft.TipFit | None = None
    for eff in effs:
        for ref in refs:
            pos, quat = fr.relative_starts(ok, eff, ref)
            ball = ft.fit_ball(pos, quat, level, s.min_tol)
            d, a = ball.distances(pos, quat)
            cand = ft.TipFit(eff, ref, ball, float(np.median(d)), float(np.median(a)))
            if best is None or (ball.tol_xyz, ball.tol_rpy) < (best.ball.tol_xyz - 1e-4,
                                                                best.ball.tol_rpy):
                best = cand
    return best


def _shrink_tip(best: ft.TipFit, ok: list[Demonstration], bad: list[Demonstration],
                s: LearnSettings) -> None:
    usable = [d for d in bad if _has(d, best)]
    if usable:
        ball, n = ft.shrink_ball(best.ball, fr.relative_starts(ok, best.effector,
                                                               best.reference),
                                 fr.relative_starts(usable, best.effector, best.reference))
        best.ball, best.shrunk_by = ball, n


def _has(d: Demonstration, tip: ft.TipFit) -> bool:
    return (fr.effector_pose(d.start, d, tip.effector) is not None
            and fr.reference_pose(d.start, d, tip.reference) is not None)


def _base(ok: list[Demonstration], params: list[str], s: LearnSettings, level: float
          ) -> ft.BaseFit | None:
    if any(d.start.base is None for d in ok):
        return None
    best: ft.BaseFit | None = None
    for p in params:
        if any(d.start.object(d.args.get(p, "")) is None
               or d.start.object(d.args.get(p, "")).held_by is not None for d in ok):
            continue
        pts = ft.centred_yaw(fr.base_in(ok, p))
        box = ft.fit_box(pts, level)
        if best is None or float(np.prod((box.hi - box.lo)[:2])) < float(
                np.prod((best.box.hi - best.box.lo)[:2])):
            best = ft.BaseFit(p, box)
    return best


def _shrink_base(best: ft.BaseFit, ok: list[Demonstration], bad: list[Demonstration],
                 s: LearnSettings) -> None:
    usable = [d for d in bad if d.start.base is not None
              and d.start.object(d.args.get(best.param, "")) is not None]
    if usable:
        centre = float(np.mean(best.box.lo[2:] + best.box.hi[2:]) / 2)
        bad_pts = fr.base_in(usable, best.param)
        bad_pts[:, 2] = centre + ((bad_pts[:, 2] - centre + math.pi) % (2 * math.pi) - math.pi)
        best.box, best.shrunk_by = ft.shrink_box(best.box, ft.centred_yaw(
            fr.base_in(ok, best.param)), bad_pts)


def _initiation(env: ft.EnvelopeFit, ok: list[Demonstration], bad: list[Demonstration],
                params: list[str], groups: list[str], s: LearnSettings) -> None:
    """Tip and base fitted at a common level, raised until together they hold
    ``coverage`` of the successes (each alone at ``coverage`` would hold less), then
    shrunk where failures concentrate."""
    level = s.coverage
    for level in np.linspace(s.coverage, 1.0, 21):
        env.tip = _tip(ok, params, groups, s, float(level))
        env.base = _base(ok, params, s, float(level))
        if figures(ok, env).successes_inside >= math.ceil(s.coverage * len(ok) - 1e-9):
            break
    if env.tip is not None:
        _shrink_tip(env.tip, ok, bad, s)
    if env.base is not None:
        _shrink_base(env.base, ok, bad, s)


#: at most this many sweep boxes, each around a stretch of the runs
MAX_SWEEP_BOXES = 4


def _sweep(ok: list[Demonstration], ref: fr.Reference, margin: float) -> ft.SweepFit | None:
    """Boxes, square to the reference object's frame, around consecutive stretches of
    the runs (the first quarter of every run's samples, the second...): as few as
    hold the points in at most nine tenths of the volume of one fewer. Why square to
    the reference: refinement checks a sweep as the world-aligned box around it, and
    a box turned against the room grows in that check; objects stand square to their
    rooms. Why stretches: one box around an arc (a door's swing) covers the corner the
    arc goes round, often a wall's. The smallest oriented box and the convex hull
    (trimesh) of all the points are reported beside them."""
    pts, when = fr.swept_points(ok, fr.Reference(ref.param))
    if len(pts) < 4:
        return None
    import trimesh

    best: list[tuple[np.ndarray, np.ndarray]] = []
    best_volume = math.inf
    for k in range(1, MAX_SWEEP_BOXES + 1):
        edges = np.linspace(0.0, 1.0, k + 1)
        boxes = []
        for lo_f, hi_f in itertools.pairwise(edges):
            part = pts[(when >= lo_f - 1e-9) & (when <= hi_f + 1e-9)]
            if len(part):
                boxes.append((part.min(axis=0) - margin, part.max(axis=0) + margin))
        volume = sum(float(np.prod(hi - lo)) for lo, hi in boxes)
        if volume < 0.9 * best_volume:
            best, best_volume = boxes, volume
    _, obb = trimesh.bounds.oriented_bounds(pts)
    try:
        hull = float(trimesh.convex.convex_hull(pts).volume)
    except Exception:  # coplanar or degenerate points: a hull without volume
        hull = 0.0
    return ft.SweepFit(ref.param, [(hi - lo, (lo + hi) / 2) for lo, hi in best],
                       best_volume, hull, len(pts),
                       float(np.prod(np.asarray(obb) + 2 * margin)))


def _predictable(env: ft.EnvelopeFit) -> None:
    """Keep the termination only if the start predicts the end: if the ends, seen from
    their starts, spread wider than the starts themselves, the end depends on more
    than where the skill began (where a pushed door stopped), and the planner's
    nominal motion, a path to one end pose, would plan for an end that does not come."""
    t, tip = env.termination, env.tip
    if t is None or tip is None or t.tol_xyz <= max(tip.ball.tol_xyz, 0.02):
        return
    env.notes.append(f"no termination written: the ends spread {100 * t.tol_xyz:.1f} cm "
                     f"from their mean seen from the start, wider than the starts "
                     f"({100 * tip.ball.tol_xyz:.1f} cm): the end is not set by the start")
    env.termination, env.via = None, []


def inside(d: Demonstration, f: ft.EnvelopeFit) -> bool:
    """Does the demonstration start inside the learned initiation?"""
    if f.tip is not None:
        if not _has(d, f.tip):
            return False
        pos, quat = fr.relative_starts([d], f.tip.effector, f.tip.reference)
        if not bool(f.tip.ball.inside(pos, quat)[0]):
            return False
    if f.base is not None:
        if d.start.base is None or d.start.object(d.args.get(f.base.param, "")) is None:
            return False
        pt = fr.base_in([d], f.base.param)
        centre = float(f.base.box.lo[2] + f.base.box.hi[2]) / 2
        pt[:, 2] = centre + ((pt[:, 2] - centre + math.pi) % (2 * math.pi) - math.pi)
        if not bool(f.base.box.inside(pt)[0]):
            return False
    return True


def figures(demos: list[Demonstration], f: ft.EnvelopeFit) -> Figures:
    out = Figures()
    for d in demos:
        ins = inside(d, f)
        if d.success:
            out.successes += 1
            out.successes_inside += int(ins)
        else:
            out.failures += 1
            out.failures_outside += int(not ins)
    return out


def learn(demos: list[Demonstration], skill: str, params: list[str], groups: list[str],
          s: LearnSettings) -> Learned:
    """Fit the envelope of ``skill`` (its declared ``params``, the robot's tipped
    ``groups``) from its demonstrations; the caller has checked there are successes."""
    train, held = split(demos, s.holdout, s.seed)
    ok = [d for d in train if d.success]
    bad = [d for d in train if not d.success]
    env = ft.EnvelopeFit()
    _initiation(env, ok, bad, params, groups, s)
    if env.tip is not None:
        pos, quat = fr.displacements(ok, env.tip.effector)
        if len(pos):
            env.termination = ft.fit_ball(pos, quat, s.termination_coverage, s.min_tol)
            d, a = env.termination.distances(pos, quat)
            env.term_spread = (float(np.median(d)), float(np.median(a)))
            env.via = ft.via_points([fr.effector_path(x, env.tip.effector) for x in ok],
                                    env.termination.xyz, env.termination.tol_xyz)
            _predictable(env)
        env.sweep = _sweep(ok, env.tip.reference, s.sweep_margin)
    else:
        env.notes.append("no effector and reference frame common to every success: "
                         "no tip target learned")
    return Learned(skill, env, len(demos), figures(train, env), figures(held, env))
