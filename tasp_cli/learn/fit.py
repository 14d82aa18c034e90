"""Fit a skill's kinematic envelope to demonstrations (docs/demonstrations.md, "The fit").

Initiation: among the candidate pairings of effector and reference frame
(learn/frames.py), keep the one under which the successful starts agree best
(smallest positional spread at the stated coverage); the target is their mean pose,
the tolerances the smallest radius and angle that hold ``coverage`` of them. Failures
then shrink the region where they concentrate: a bound is pulled in past a failure
(or the ball slid away from them) while that puts more failures outside than
successes, so only parts of the region where failures outnumber successes go. The
base region is a box in x, y and yaw in the planar frame of the object that holds the
base starts tightest, fitted and shrunk the same way.
Termination: the end pose of the same effector in its start frame. Sweep: the box,
square to the reference's frame, of every swept tip and held-object position.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tasp_cli.learn import frames as fr
from tasp_cli.world.transforms import angle_between, normalize, quat_to_rpy, wrap_angle


@dataclass(frozen=True)
class Ball:
    """A pose target with a position radius and an angle: the manifest's tip target."""

    xyz: np.ndarray
    quat: np.ndarray
    tol_xyz: float
    tol_rpy: float

    def distances(self, pos: np.ndarray, quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = np.linalg.norm(pos - self.xyz, axis=1) if len(pos) else np.zeros(0)
        a = np.array([angle_between(q, self.quat) for q in quat])
        return d, a

    def inside(self, pos: np.ndarray, quat: np.ndarray) -> np.ndarray:
        d, a = self.distances(pos, quat)
        return (d <= self.tol_xyz + 1e-12) & (a <= self.tol_rpy + 1e-12)

    @property
    def rpy(self) -> tuple[float, float, float]:
        return tuple(float(v) for v in quat_to_rpy(self.quat))  # type: ignore[return-value]


@dataclass(frozen=True)
class Box3:
    """A base region: [lo, hi] in x, y and yaw (yaw relative to ``centre_yaw``)."""

    lo: np.ndarray
    hi: np.ndarray

    def inside(self, pts: np.ndarray) -> np.ndarray:
        if not len(pts):
            return np.zeros(0, dtype=bool)
        return np.all((pts >= self.lo - 1e-12) & (pts <= self.hi + 1e-12), axis=1)


@dataclass
class TipFit:
    effector: fr.Effector
    reference: fr.Reference
    ball: Ball
    spread_m: float                       # median distance of successes to the target
    spread_rad: float
    shrunk_by: int = 0                    # failures the shrinking put outside


@dataclass
class BaseFit:
    param: str
    box: Box3
    shrunk_by: int = 0


@dataclass
class SweepFit:
    param: str
    boxes: list[tuple[np.ndarray, np.ndarray]]     # (extents, centre) in the reference
    box_volume: float
    hull_volume: float
    points: int
    obb_volume: float = 0.0               # the smallest oriented box, padded alike


@dataclass
class EnvelopeFit:
    """The learned initiation (tip, base), termination and sweep, with its residuals."""

    tip: TipFit | None = None
    base: BaseFit | None = None
    termination: Ball | None = None
    term_spread: tuple[float, float] = (0.0, 0.0)
    #: positions (in the start frame) the successes' paths pass through, when they bend
    #: away from the straight line to the end
    via: list[np.ndarray] = field(default_factory=list)
    sweep: SweepFit | None = None
    notes: list[str] = field(default_factory=list)


def mean_quat(quat: np.ndarray) -> np.ndarray:
    """The average orientation: principal eigenvector of sum q q^T (sign-free)."""
    m = np.einsum("ni,nj->ij", quat, quat)
    w, v = np.linalg.eigh(m)
    q = v[:, int(np.argmax(w))]
    return normalize(q if q[3] >= 0 else -q)


def _chi_radius(sq_mean: float, dof: int, level: float) -> float:
    """The radius holding ``level`` of an isotropic normal with mean squared distance
    ``sq_mean`` (chi-square quantile by Wilson and Hilferty's cube-root rule)."""
    from statistics import NormalDist

    z = NormalDist().inv_cdf(min(level, 1.0 - 1e-9))
    k = float(dof)
    q = k * (1.0 - 2.0 / (9.0 * k) + z * math.sqrt(2.0 / (9.0 * k))) ** 3
    return math.sqrt(max(q, 0.0) * sq_mean / k)


def covering(d: np.ndarray, a: np.ndarray, coverage: float) -> tuple[float, float]:
    """The smallest (radius, angle), each a quantile of its own residuals at a common
    level, such that ``coverage`` of the points are within both. Each is at least the
    same quantile of a normal spread fitted to the residuals: with tens of
    demonstrations the empirical 95th percentile is close to the largest residual
    seen, and new starts fall outside it far more often than 5% of the time."""
    n = len(d)
    need = math.ceil(coverage * n - 1e-9)
    r, t = float(d.max()), float(a.max())
    for level in np.linspace(coverage, 1.0, 41):
        r, t = float(np.quantile(d, level)), float(np.quantile(a, level))
        if int(np.sum((d <= r) & (a <= t))) >= need:
            break
    if n >= 3:
        r = max(r, _chi_radius(float(np.mean(d ** 2)) * n / (n - 1), 3, coverage))
        t = max(t, _chi_radius(float(np.mean(a ** 2)) * n / (n - 1), 3, coverage))
    return r, t


def fit_ball(pos: np.ndarray, quat: np.ndarray, coverage: float,
             floor: tuple[float, float] = (0.0, 0.0)) -> Ball:
    centre, q = pos.mean(axis=0), mean_quat(quat)
    d = np.linalg.norm(pos - centre, axis=1)
    a = np.array([angle_between(x, q) for x in quat])
    r, t = covering(d, a, coverage)
    return Ball(centre, q, max(r, floor[0]), max(t, floor[1]))


def _ball_moves(ball: Ball, bad: tuple[np.ndarray, np.ndarray], f_in: np.ndarray
                ) -> list[Ball]:
    """Smaller or slid balls: the radius or the angle cut just inside a failure, or
    the centre slid away from the failures inside by a tenth to three tenths of the
    radius."""
    df, af = ball.distances(*bad)
    out = []
    for cut in sorted(set(df[f_in].tolist()), reverse=True)[:8]:
        out.append(Ball(ball.xyz, ball.quat, cut * (1 - 1e-6), ball.tol_rpy))
    for cut in sorted(set(af[f_in].tolist()), reverse=True)[:8]:
        out.append(Ball(ball.xyz, ball.quat, ball.tol_xyz, cut * (1 - 1e-6)))
    away = ball.xyz - bad[0][f_in].mean(axis=0)
    if np.linalg.norm(away) > 1e-9:
        u = away / np.linalg.norm(away)
        for t in (0.1, 0.2, 0.3):
            out.append(Ball(ball.xyz + t * ball.tol_xyz * u, ball.quat, ball.tol_xyz,
                            ball.tol_rpy))
    return out


def shrink_ball(ball: Ball, ok: tuple[np.ndarray, np.ndarray],
                bad: tuple[np.ndarray, np.ndarray]) -> tuple[Ball, int]:
    """Cut or slide the ball away from the failures while a move puts more failures
    outside than successes (a part of the region where failures outnumber successes);
    returns the ball and how many failures it put outside."""
    start = int(ball.inside(*bad).sum())
    for _ in range(4 * len(bad[0])):
        s_in, f_in = ball.inside(*ok), ball.inside(*bad)
        ns, nf = int(s_in.sum()), int(f_in.sum())
        if nf == 0:
            break
        best: tuple[int, Ball] | None = None
        for nb in _ball_moves(ball, bad, f_in):
            net = (nf - int(nb.inside(*bad).sum())) - (ns - int(nb.inside(*ok).sum()))
            if net > 0 and (best is None or net > best[0]):
                best = (net, nb)
        if best is None:
            break
        ball = best[1]
    return ball, start - int(ball.inside(*bad).sum())


def fit_box(pts: np.ndarray, coverage: float) -> Box3:
    """Per-axis central quantiles, widened together until ``coverage`` are inside, then
    each side moved out by the axis's range over n + 1: the expected gap between the
    outermost of n uniform draws and the end of their interval. With tens of
    demonstrations the quantiles sit on the outermost starts seen, and new starts
    fall outside far more often than the coverage says; a normal model would reach
    past where any demonstration went."""
    need = math.ceil(coverage * len(pts) - 1e-9)
    box = Box3(pts.min(axis=0), pts.max(axis=0))
    for level in np.linspace(coverage, 1.0, 41):
        tail = (1.0 - level) / 2.0
        cand = Box3(np.quantile(pts, tail, axis=0), np.quantile(pts, 1.0 - tail, axis=0))
        if int(cand.inside(pts).sum()) >= need:
            box = cand
            break
    gap = (pts.max(axis=0) - pts.min(axis=0)) / (len(pts) + 1)
    return Box3(box.lo - gap, box.hi + gap)


def shrink_box(box: Box3, ok: np.ndarray, bad: np.ndarray) -> tuple[Box3, int]:
    """Move one side of the box in, just past a failure inside, while a move puts more
    failures outside than successes."""
    start = int(box.inside(bad).sum())
    for _ in range(len(bad)):
        s_in, f_in = box.inside(ok), box.inside(bad)
        ns, nf = int(s_in.sum()), int(f_in.sum())
        if nf == 0:
            break
        best: tuple[int, Box3] | None = None
        for axis in range(3):
            for v in sorted(set(bad[f_in, axis].tolist())):
                for side in (0, 1):
                    lo, hi = box.lo.copy(), box.hi.copy()
                    if side == 0:
                        lo[axis] = v + 1e-6
                    else:
                        hi[axis] = v - 1e-6
                    if lo[axis] > hi[axis]:
                        continue
                    nb = Box3(lo, hi)
                    net = (nf - int(nb.inside(bad).sum())) - (ns - int(nb.inside(ok).sum()))
                    if net > 0 and (best is None or net > best[0]):
                        best = (net, nb)
        if best is None:
            break
        box = best[1]
    return box, start - int(box.inside(bad).sum())


def resample(path: list[np.ndarray], fractions: np.ndarray) -> np.ndarray | None:
    """Points at the given fractions of a path's length (from the origin: the start)."""
    pts = np.array([np.zeros(3), *path])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    total = float(seg.sum())
    if total < 1e-9:
        return None
    at = np.concatenate([[0.0], np.cumsum(seg)]) / total
    return np.array([[np.interp(f, at, pts[:, k]) for k in range(3)] for f in fractions])


def via_points(paths: list[list[np.ndarray]], end: np.ndarray, tol: float, n: int = 3
               ) -> list[np.ndarray]:
    """The mean path at n evenly spaced fractions of its length, if it strays from the
    straight line to ``end`` by more than ``tol`` (a straight path needs none: the
    planner's nominal motion is a straight line), and only where the demonstrations
    agree: runs that spread by more than ``tol`` about their mean (a wipe's rows and
    relocations, laid out anew each run) have a mean that is no path any of them took,
    so they give none (their sweep volume keeps the room they need)."""
    fractions = np.arange(1, n + 1) / (n + 1)
    rows = [r for p in paths if (r := resample(p, fractions)) is not None]
    if not rows:
        return []
    mean = np.mean(rows, axis=0)
    spread = np.linalg.norm(np.asarray(rows) - mean[None], axis=2).mean(axis=0)
    if float(np.max(spread)) > tol:
        return []
    line = fractions[:, None] * np.asarray(end)[None, :]
    if float(np.max(np.linalg.norm(mean - line, axis=1))) <= tol:
        return []
    return list(mean)


def centred_yaw(pts: np.ndarray) -> np.ndarray:
    """Yaw values unwrapped about their circular mean (a range may straddle +-pi)."""
    out = pts.copy()
    mean = math.atan2(float(np.sin(pts[:, 2]).mean()), float(np.cos(pts[:, 2]).mean()))
    out[:, 2] = mean + wrap_angle(pts[:, 2] - mean)
    return out
