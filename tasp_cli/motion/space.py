"""The configuration space a planner searches, as plain arrays: names, bounds, which
dimensions wrap.

Why: every planner here (OMPL, the grid lattice, the shortcutter, the dense validator,
the time parameterization) needs the same few operations on configurations -- the
difference between two of them, interpolation, stepping a segment at a resolution.
Keeping them in one small numpy class means the OMPL space is *derived* from it, so
the Python side and OMPL never disagree about bounds, and code that runs without OMPL
(the shortcutter, the validator) interpolates angles the same way OMPL does.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tasp_cli.motion.result import MotionError

SpaceKind = Literal["vector", "se2", "se2+vector"]
Array = NDArray[np.float64]

TWO_PI = 2.0 * math.pi


def wrap_angle(a: ArrayLike) -> Array:
    """Angles into [-pi, pi)."""
    return (np.asarray(a, dtype=float) + math.pi) % TWO_PI - math.pi


@dataclass(frozen=True, eq=False)
class JointSpace:
    """A box of joint values; with ``kind`` "se2" or "se2+vector" the first three
    dimensions are a planar base (x, y, yaw) and yaw wraps around.

    The metric is the Euclidean norm of the (wrap-aware) difference: metres and
    radians weigh the same, which for a base about a metre long is the right scale."""

    names: tuple[str, ...]
    lower: Array
    upper: Array
    kind: SpaceKind = "vector"
    wrap: NDArray[np.bool_] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        lo = np.asarray(self.lower, dtype=float).reshape(-1)
        hi = np.asarray(self.upper, dtype=float).reshape(-1)
        n = len(self.names)
        if lo.shape != (n,) or hi.shape != (n,):
            raise ValueError(f"a space of {n} joints needs {n} lower and upper bounds, got "
                             f"{lo.size} and {hi.size}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo <= hi)):
            raise ValueError("joint bounds must be finite with lower <= upper")
        if self.kind != "vector" and n < 3:
            raise ValueError(f"a '{self.kind}' space needs the base's x, y, yaw first")
        if self.kind == "se2" and n != 3:
            raise ValueError("an 'se2' space has exactly three dimensions; use 'se2+vector'")
        wrap = np.zeros(n, dtype=bool)
        if self.kind != "vector":
            wrap[2] = True
            lo[2], hi[2] = -math.pi, math.pi
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        object.__setattr__(self, "wrap", wrap)
        object.__setattr__(self, "names", tuple(self.names))

    # ------------------------------------------------------------------ basics
    @property
    def dim(self) -> int:
        return len(self.names)

    @property
    def extent(self) -> float:
        """Length of the space's diagonal (yaw counts pi: the farthest two headings)."""
        span = np.where(self.wrap, math.pi, self.upper - self.lower)
        return float(np.linalg.norm(span))

    def check_dim(self, q: ArrayLike, what: str) -> Array:
        """``q`` as a float vector of this space's dimension, or a clear MotionError
        (writing past an OMPL state's dimension corrupts the heap, so we check first)."""
        arr = np.asarray(q, dtype=float)
        if arr.ndim != 1 or arr.shape[0] != self.dim:
            raise MotionError(f"{what} has {arr.size} values {tuple(arr.shape)}; this space has "
                             f"{self.dim} joints: {', '.join(self.names)}")
        if not np.all(np.isfinite(arr)):
            raise MotionError(f"{what} has non-finite values: {arr.tolist()}")
        return arr

    def normalize(self, q: ArrayLike) -> Array:
        """Wrap the angular dimensions into [-pi, pi)."""
        arr = np.array(q, dtype=float)
        if self.wrap.any():
            arr[..., self.wrap] = wrap_angle(arr[..., self.wrap])
        return arr

    def snap(self, q: Array, tol: float) -> Array:
        """``q`` with values at most ``tol`` outside a bound moved onto it (wrapping
        dimensions untouched): a configuration written at a joint limit and read back
        rounded (bundles keep 1e-6) is at the limit, not past it."""
        lo, hi = self.lower, self.upper
        near = ((q < lo) & (q >= lo - tol)) | ((q > hi) & (q <= hi + tol))
        if not np.any(near & ~self.wrap):
            return q
        return np.where(near & ~self.wrap, np.clip(q, lo, hi), q)

    def out_of_bounds(self, q: Array, tol: float = 1e-9) -> list[str]:
        """Names of the joints of ``q`` outside their bounds (wrapping ones never are)."""
        bad = ((q < self.lower - tol) | (q > self.upper + tol)) & ~self.wrap
        return [n for n, b in zip(self.names, bad, strict=True) if b]

    # ------------------------------------------------------------- geometry
    def difference(self, a: ArrayLike, b: ArrayLike) -> Array:
        """b - a, the short way round for wrapping dimensions."""
        d = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
        if self.wrap.any():
            d[..., self.wrap] = wrap_angle(d[..., self.wrap])
        return d

    def distance(self, a: ArrayLike, b: ArrayLike) -> float:
        return float(np.linalg.norm(self.difference(a, b)))

    def interpolate(self, a: ArrayLike, b: ArrayLike, t: ArrayLike) -> Array:
        """States at fractions ``t`` (scalar or 1-D) of the way from a to b."""
        a = np.asarray(a, dtype=float)
        tt = np.asarray(t, dtype=float)
        out = a + np.multiply.outer(tt, self.difference(a, b))
        return self.normalize(out)

    def segment_count(self, a: ArrayLike, b: ArrayLike, step: float) -> int:
        """Pieces a segment is cut into so no state is more than ``step`` from the next."""
        return max(1, math.ceil(self.distance(a, b) / step - 1e-12))

    def segment_states(self, a: ArrayLike, b: ArrayLike, step: float) -> Array:
        """The interior states of a-b at resolution ``step`` (endpoints excluded),
        ordered coarse to fine (midpoint first), so a blocked segment fails early."""
        n = self.segment_count(a, b, step)
        if n <= 1:
            return np.empty((0, self.dim))
        return self.interpolate(a, b, bisection_order(n) / n)

    def path_length(self, path: Array) -> float:
        if len(path) < 2:
            return 0.0
        return float(np.linalg.norm(self.difference(path[:-1], path[1:]), axis=1).sum())


def bisection_order(n: int) -> Array:
    """1..n-1 in van der Corput order: n/2 first, then the quarters, and so on (cached:
    dense validation asks for the same few hundred counts over and over)."""
    return np.array(_bisection(n), dtype=float)


@functools.lru_cache(maxsize=1024)
def _bisection(n: int) -> tuple[int, ...]:
    if n <= 1:
        return ()
    order: list[int] = []
    seen = {0, n}
    queue = [(0, n)]
    while queue:
        nxt: list[tuple[int, int]] = []
        for lo, hi in queue:
            if hi - lo < 2:
                continue
            mid = (lo + hi) // 2
            if mid not in seen:
                seen.add(mid)
                order.append(mid)
            nxt += [(lo, mid), (mid, hi)]
        queue = nxt
    return tuple(order)


def concat(spaces: Sequence[JointSpace]) -> JointSpace:
    """The product of spaces (a base followed by arms): only the first may be planar."""
    if any(s.kind != "vector" for s in spaces[1:]):
        raise ValueError("only the first space of a product may be a planar base")
    names = tuple(n for s in spaces for n in s.names)
    if len(set(names)) != len(names):
        raise ValueError(f"joints appear twice in {names}")
    first = spaces[0].kind
    kind: SpaceKind = first if len(spaces) == 1 else ("vector" if first == "vector"
                                                     else "se2+vector")
    return JointSpace(names, np.concatenate([s.lower for s in spaces]),
                      np.concatenate([s.upper for s in spaces]), kind)
