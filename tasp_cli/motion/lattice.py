"""Search on an (x, y, heading) lattice over a footprint-dilated occupancy grid.

Why a lattice and not a disc: Spot's padded footprint is 1.2 x 0.6 m and the doorway
is 0.9 m wide, so a disc that contains the robot cannot pass; the robot can, facing
the doorway. Each heading gets its own configuration-space obstacle (the occupancy
correlated with the footprint at that heading), computed with FFTs in one pass.
Connectivity (scipy's labelling, with the heading axis wrapped): if start and goal lie
in different components the answer is a definite "no path", found in milliseconds, and
the components' boundaries say which objects closed the way. ``navigate`` asks for it
only when a budgeted A* did not reach the goal at once; within one component A* is
bounded by its expansions only.

Moves: the 8 neighbours in x, y at the same heading (a diagonal only when both of its
orthogonal neighbours are free, so no corner is cut) and a turn in place to the next
heading. Reachability is therefore that of the 4-connected lattice.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from tasp_cli.motion.grid import FootprintKernels, Mask

State = tuple[int, int, int]   # (heading, i, j)


def cspace_obstacles(occupied: Mask, fk: FootprintKernels, *,
                     outside_occupied: bool = True) -> Mask:
    """(H, nx, ny): True where the footprint at heading h, centred on cell (i, j),
    overlaps an occupied cell (or, with ``outside_occupied``, leaves the grid).

    A correlation of the occupancy with each heading's kernel, by FFT (numpy's: the
    import of scipy.signal alone costs over a second)."""
    r = fk.radius
    occ = np.pad(occupied.astype(float), r, constant_values=1.0 if outside_occupied else 0.0)
    out = np.zeros((fk.headings, *occupied.shape), dtype=bool)
    if not occ.any():
        return out
    k = 2 * r + 1
    shape = (occ.shape[0] + k - 1, occ.shape[1] + k - 1)
    focc = np.fft.rfft2(occ, shape)
    nx, ny = occupied.shape
    for h, kern in enumerate(fk.kernels):
        # correlation = convolution with the flipped kernel; full output, then the
        # part where the kernel centre sits on an original (unpadded) cell
        full = np.fft.irfft2(focc * np.fft.rfft2(kern[::-1, ::-1].astype(float), shape), shape)
        out[h] = full[2 * r : 2 * r + nx, 2 * r : 2 * r + ny] > 0.5
    return out


def components(free: Mask) -> NDArray[np.int_]:
    """Connected components of the free lattice (4-neighbours in x, y; headings
    adjacent, the last next to the first). 0 marks blocked states."""
    from scipy import ndimage

    st = np.zeros((3, 3, 3), dtype=bool)
    st[1, 1, 1] = st[0, 1, 1] = st[2, 1, 1] = True
    st[1, 0, 1] = st[1, 2, 1] = st[1, 1, 0] = st[1, 1, 2] = True
    labels, n = ndimage.label(free, structure=st)
    both = free[0] & free[-1]
    if n and both.any():                    # merge across the heading wrap
        parent = np.arange(n + 1)

        def root(a: int) -> int:
            while parent[a] != a:
                parent[a] = parent[parent[a]]
                a = int(parent[a])
            return a

        pairs = np.unique(np.stack([labels[0][both], labels[-1][both]], axis=1), axis=0)
        for a, b in pairs:
            ra, rb = root(int(a)), root(int(b))
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
        lut = np.array([root(a) for a in range(n + 1)])
        labels = lut[labels]
    return labels


def boundary(region: Mask) -> Mask:
    """Lattice states outside ``region`` adjacent to it (same neighbourhood as
    ``components``)."""
    grown = region.copy()
    grown[:, 1:, :] |= region[:, :-1, :]
    grown[:, :-1, :] |= region[:, 1:, :]
    grown[:, :, 1:] |= region[:, :, :-1]
    grown[:, :, :-1] |= region[:, :, 1:]
    grown |= np.roll(region, 1, axis=0) | np.roll(region, -1, axis=0)
    return grown & ~region


def astar(free: Mask, start: State, goals: Sequence[State], *, resolution: float,
          turn_cost: float, max_expansions: int,
          weight: float = 1.0) -> tuple[list[State] | None, int]:
    """Cheapest lattice path from start to any goal: cost is distance travelled plus
    ``turn_cost`` per heading step; ``weight`` > 1 inflates the heuristic (faster,
    at most that factor costlier). Returns (states or None, expansions).

    Written for CPython speed: flat Python lists instead of numpy scalar indexing
    (which costs ~100 ns an access), a move table of index offsets."""
    hn, nx, ny = free.shape
    layer = nx * ny
    goal_set = {(h * nx + i) * ny + j for h, i, j in goals}
    heuristic = _heuristic(goals, hn, resolution, turn_cost, weight)
    successors = _successors(free, turn_cost, resolution)
    s = (start[0] * nx + start[1]) * ny + start[2]
    g: dict[int, float] = {s: 0.0}
    parent: dict[int, int] = {s: -1}
    heap = [(heuristic(start[0], start[1] * resolution, start[2] * resolution), 0.0, s)]
    closed: set[int] = set()
    expansions = 0
    push, pop = heapq.heappush, heapq.heappop
    while heap and expansions < max_expansions:
        _, gc, idx = pop(heap)
        if idx in closed:
            continue
        closed.add(idx)
        if idx in goal_set:
            return _unwind(parent, idx, layer, ny), expansions
        expansions += 1
        for n_idx, c, h2, a, b in successors(idx):
            ng = gc + c
            if n_idx not in closed and ng < g.get(n_idx, math.inf) - 1e-12:
                g[n_idx] = ng
                parent[n_idx] = idx
                push(heap, (ng + heuristic(h2, a * resolution, b * resolution), ng, n_idx))
    return None, expansions


def _heuristic(goals: Sequence[State], hn: int, resolution: float, turn_cost: float,
               weight: float) -> Callable[[int, float, float], float]:
    """The straight-line distance plus the fewest heading steps to the nearest goal,
    times ``weight``: admissible at weight 1, since no move is cheaper than that."""
    targets = [(h, i * resolution, j * resolution) for h, i, j in goals]
    hypot = math.hypot

    def heuristic(h: int, x: float, y: float) -> float:
        best = math.inf
        for th, tx, ty in targets:
            dh = (th - h) % hn
            c = hypot(tx - x, ty - y) + min(dh, hn - dh) * turn_cost
            if c < best:
                best = c
        return best * weight

    return heuristic


def _successors(free: Mask, turn_cost: float, resolution: float
                ) -> Callable[[int], list[tuple[int, float, int, int, int]]]:
    """The free neighbours of a flat state index as (index, cost, heading, i, j): the 8
    moves in x, y (a diagonal only when both orthogonal neighbours are free, so that no
    corner is cut) and a turn in place to either next heading."""
    hn, nx, ny = free.shape
    layer = nx * ny
    ok = free.reshape(-1).tolist()
    moves = [(di, dj, di * ny + dj, math.hypot(di, dj) * resolution)
             for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)]

    def successors(idx: int) -> list[tuple[int, float, int, int, int]]:
        h, rest = divmod(idx, layer)
        i, j = divmod(rest, ny)
        succ: list[tuple[int, float, int, int, int]] = []
        for di, dj, off, c in moves:
            a, b = i + di, j + dj
            n_idx = idx + off
            if not (0 <= a < nx and 0 <= b < ny) or not ok[n_idx]:
                continue
            if di and dj and not (ok[idx + di * ny] and ok[idx + dj]):
                continue
            succ.append((n_idx, c, h, a, b))
        for dh in (-1, 1):
            h2 = (h + dh) % hn
            n_idx = idx + (h2 - h) * layer
            if ok[n_idx]:
                succ.append((n_idx, turn_cost, h2, i, j))
        return succ

    return successors


def _unwind(parent: dict[int, int], idx: int, layer: int, ny: int) -> list[State]:
    """The states from the start to ``idx`` along ``parent``."""
    out: list[State] = []
    while idx != -1:
        h, rest = divmod(idx, layer)
        out.append((h, *divmod(rest, ny)))
        idx = parent[idx]
    return out[::-1]
