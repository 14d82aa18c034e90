"""Fit a skill's kinematic envelope to demonstrations (docs/demonstrations.md, "The fit").

Initiation: among the candidate pairings of effector and reference frame
(learn/frames.py), keep the one under which the successful starts agree best
(smallest positional spread at the stated coverage); the target is their mean pose,
the tolerances the smallest radius and angle that hold ``coverage`` of them. Failures
then shrink the region where they concentrate: while more than ``1 - coverage`` of
the starts inside failed, the bound is pulled in past the failure that costs the
fewest successes. The base region is a box in x, y and yaw in the planar frame of
the object that holds the base starts tightest, fitted and shrunk the same way.
Termination: the end pose of the same effector in its start frame. Sweep: the
oriented bounding box (trimesh) of every swept tip and held-object position.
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
    extents: np.ndarray
    xyz: np.ndarray
    rpy: np.ndarray
    box_volume: float
    hull_volume: float
    points: int


@dataclass
class EnvelopeFit:
    """The learned initiation (tip, base), termination and sweep, with its residuals."""

    tip: TipFit | None = None
    base: BaseFit | None = None
    termination: Ball | None = None
    term_spread: tuple[float, float] = (0.0, 0.0)
    sweep: SweepFit | None = None
    notes: list[str] = field(default_factory=list)


def mean_quat(quat: np.ndarray) -> np.ndarray:
    """The average orientation: principal eigenvector of sum q q^T (sign-free)."""
    m = np.einsum("ni,nj->ij", quat, quat)
    w, v = np.linalg.eigh(m)
    q = v[:, int(np.argmax(w))]
    return normalize(q if q[3] >= 0 else -q)


def covering(d: np.ndarray, a: np.ndarray, coverage: float) -> tuple[float, float]:
    """The smallest (radius, angle), each a quantile of its own residuals at a common
    level, such that ``coverage`` of the points are within both."""
    n = len(d)
    need = math.ceil(coverage * n - 1e-9)
    for level in np.linspace(coverage, 1.0, 41):
        r, t = float(np.quantile(d, level)), float(np.quantile(a, level))
        if int(np.sum((d <= r) & (a <= t))) >= need:
            return r, t
    return float(d.max()), float(a.max())


def fit_ball(pos: np.ndarray, quat: np.ndarray, coverage: float,
             floor: tuple[float, float] = (0.0, 0.0)) -> Ball:
    centre, q = pos.mean(axis=0), mean_quat(quat)
    d = np.linalg.norm(pos - centre, axis=1)
    a = np.array([angle_between(x, q) for x in quat])
    r, t = covering(d, a, coverage)
    return Ball(centre, q, max(r, floor[0]), max(t, floor[1]))


def shrink_ball(ball: Ball, ok: tuple[np.ndarray, np.ndarray],
                bad: tuple[np.ndarray, np.ndarray], coverage: float) -> tuple[Ball, int]:
    """Pull the radius or the angle in past the failures inside while more than
    ``1 - coverage`` of the starts inside failed; returns the ball and how many
    failures it put outside."""
    excluded = 0
    for _ in range(len(bad[0])):
        s_in, f_in = ball.inside(*ok), ball.inside(*bad)
        ns, nf = int(s_in.sum()), int(f_in.sum())
        if nf == 0 or nf <= (1.0 - coverage) * (ns + nf):
            break
        df, af = ball.distances(*bad)
        best: tuple[float, Ball] | None = None
        for which in ("xyz", "rpy"):
            lim = df[f_in] if which == "xyz" else af[f_in]
            cut = float(lim.max()) * (1 - 1e-6)   # just inside the outermost failure
            nb = Ball(ball.xyz, ball.quat, cut if which == "xyz" else ball.tol_xyz,
                      cut if which == "rpy" else ball.tol_rpy)
            lost = ns - int(nb.inside(*ok).sum())
            gained = nf - int(nb.inside(*bad).sum())
            score = gained / (lost + 1.0)
            if gained > 0 and (best is None or score > best[0]):
                best = (score, nb)
        if best is None:
            break
        excluded += nf - int(best[1].inside(*bad).sum())
        ball = best[1]
    return ball, excluded


def fit_box(pts: np.ndarray, coverage: float) -> Box3:
    """Per-axis central quantiles, widened together until ``coverage`` are inside."""
    need = math.ceil(coverage * len(pts) - 1e-9)
    for level in np.linspace(coverage, 1.0, 41):
        tail = (1.0 - level) / 2.0
        box = Box3(np.quantile(pts, tail, axis=0), np.quantile(pts, 1.0 - tail, axis=0))
        if int(box.inside(pts).sum()) >= need:
            return box
    return Box3(pts.min(axis=0), pts.max(axis=0))


def shrink_box(box: Box3, ok: np.ndarray, bad: np.ndarray, coverage: float
               ) -> tuple[Box3, int]:
    """Move one side of the box in past the failures inside at a time (the side that
    loses the fewest successes per failure put outside) while too many starts inside
    failed."""
    excluded = 0
    for _ in range(len(bad)):
        s_in, f_in = box.inside(ok), box.inside(bad)
        ns, nf = int(s_in.sum()), int(f_in.sum())
        if nf == 0 or nf <= (1.0 - coverage) * (ns + nf):
            break
        best: tuple[float, Box3] | None = None
        for axis in range(3):
            vals = bad[f_in, axis]
            for side in (0, 1):
                lo, hi = box.lo.copy(), box.hi.copy()
                # past the failure nearest this side, just short of it
                if side == 0:
                    lo[axis] = float(vals.min()) + 1e-6
                else:
                    hi[axis] = float(vals.max()) - 1e-6
                if lo[axis] > hi[axis]:
                    continue
                nb = Box3(lo, hi)
                lost = ns - int(nb.inside(ok).sum())
                gained = nf - int(nb.inside(bad).sum())
                score = gained / (lost + 1.0)
                if gained > 0 and (best is None or score > best[0]):
                    best = (score, nb)
        if best is None:
            break
        excluded += nf - int(best[1].inside(bad).sum())
        box = best[1]
    return box, excluded


def centred_yaw(pts: np.ndarray) -> np.ndarray:
    """Yaw values unwrapped about their circular mean (a range may straddle +-pi)."""
    out = pts.copy()
    mean = math.atan2(float(np.sin(pts[:, 2]).mean()), float(np.cos(pts[:, 2]).mean()))
    out[:, 2] = mean + wrap_angle(pts[:, 2] - mean)
    return out
