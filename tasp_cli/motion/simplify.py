"""Shortcutting and dense validation of a path, with bounded budgets.

Why in Python rather than OMPL's PathSimplifier: simplification costs more than
planning (NOTES-deps: 56 ms to plan, 200 ms to simplify a Panda path), so it gets
an explicit budget counted in shortcut attempts *and* validity checks, and its
randomness comes from the query's numpy Generator, so it is reproducible without
touching OMPL's global state. Every check goes through the same validity callable
the planner used; the collision checks, not the Python loop, dominate the cost.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tasp_cli.motion.space import Array, JointSpace

Validity = Callable[[Array], bool]


@dataclass
class Budget:
    """Validity checks left; ``spent`` counts what was used."""

    checks: int
    spent: int = 0

    @property
    def left(self) -> int:
        return self.checks - self.spent


def segment_valid(space: JointSpace, a: Array, b: Array, is_valid: Validity, step: float,
                  budget: Budget | None = None) -> bool:
    """True if every state between a and b at resolution ``step`` is valid (the
    endpoints are assumed checked). Coarse-to-fine order, so collisions show early.
    With a budget, running out counts as invalid."""
    for q in space.segment_states(a, b, step):
        if budget is not None:
            if budget.left <= 0:
                return False
            budget.spent += 1
        if not is_valid(q):
            return False
    return True


def first_invalid(space: JointSpace, path: Array, is_valid: Validity, step: float, *,
                  begin: int = 0) -> tuple[int | None, int]:
    """Dense re-validation from segment ``begin`` on: (index of the first segment with
    an invalid state, or None if all are valid; the number of checks made). Waypoints
    are checked first; a bad waypoint k is reported as segment max(k - 1, 0)."""
    checks = 0
    for k in range(begin, len(path)):
        checks += 1
        if not is_valid(path[k]):
            return max(k - 1, 0), checks
    for k in range(begin, len(path) - 1):
        states = space.segment_states(path[k], path[k + 1], step)
        for q in states:
            checks += 1
            if not is_valid(q):
                return k, checks
    return None, checks


def _point_at(space: JointSpace, path: Array, cum: Array, s: float) -> tuple[int, Array]:
    """(segment index, state) at arc length s along the path."""
    k = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(path) - 2))
    seg = cum[k + 1] - cum[k]
    t = 0.0 if seg <= 0 else (s - cum[k]) / seg
    return k, space.interpolate(path[k], path[k + 1], min(max(t, 0.0), 1.0))


def drop_redundant(space: JointSpace, path: Array, tol: float = 1e-9) -> Array:
    """Remove repeated waypoints and waypoints on the straight line between their
    neighbours (the interpolation is linear, so they change nothing)."""
    if len(path) <= 2:
        return path
    keep = [path[0]]
    for k in range(1, len(path) - 1):
        a, b, c = keep[-1], path[k], path[k + 1]
        ab, bc = space.difference(a, b), space.difference(b, c)
        nab, nbc = np.linalg.norm(ab), np.linalg.norm(bc)
        if nab <= tol:
            continue
        if nbc > tol and np.linalg.norm(ab / nab - bc / nbc) <= 1e-9:
            continue
        keep.append(b)
    if space.distance(keep[-1], path[-1]) > tol or len(keep) == 1:
        keep.append(path[-1])
    else:
        keep[-1] = path[-1]
    return np.array(keep)


def shortcut(space: JointSpace, path: Array, is_valid: Validity, step: float,
             rng: np.random.Generator, *, max_attempts: int = 100,
             max_checks: int = 20000) -> tuple[Array, int]:
    """Random shortcutting: join two random points along the path (at arc length,
    not only at vertices, which also cuts the corners RRT leaves) by a straight
    segment when it is valid and shorter. First tries start->goal, then each vertex
    pair that skips one vertex, then random pairs. Returns (path, checks used).

    The result keeps the endpoints exactly; every new segment is checked at
    ``step``. Deterministic for a given ``rng`` state."""
    path = drop_redundant(space, np.asarray(path, dtype=float))
    budget = Budget(max_checks)
    if len(path) <= 2:
        return path, 0
    if segment_valid(space, path[0], path[-1], is_valid, step, budget):
        return np.array([path[0], path[-1]]), budget.spent
    path = _reduce_vertices(space, path, is_valid, step, budget)
    for _ in range(max_attempts):
        if budget.left <= 0 or len(path) <= 2:
            break
        seglen = np.linalg.norm(space.difference(path[:-1], path[1:]), axis=1)
        cum = np.concatenate([[0.0], np.cumsum(seglen)])
        total = cum[-1]
        if total <= 0:
            break
        s1, s2 = np.sort(rng.uniform(0.0, total, size=2))
        i, p1 = _point_at(space, path, cum, s1)
        j, p2 = _point_at(space, path, cum, s2)
        if i == j:                          # on one segment already: nothing to gain
            continue
        along = (cum[i + 1] - s1) + (cum[j] - cum[i + 1]) + (s2 - cum[j])
        if space.distance(p1, p2) >= along - 1e-9:
            continue
        budget.spent += 2                  # p1, p2 lie between checked states: check them
        if not (is_valid(p1) and is_valid(p2)):
            continue
        if not segment_valid(space, p1, p2, is_valid, step, budget):
            continue
        path = np.vstack([path[: i + 1], [p1, p2], path[j + 1 :]])
        path = drop_redundant(space, path)
    # partial shortcuts add two corners each: drop the ones that no longer matter
    return _reduce_vertices(space, path, is_valid, step, budget), budget.spent


def _reduce_vertices(space: JointSpace, path: Array, is_valid: Validity, step: float,
                     budget: Budget) -> Array:
    """One greedy pass: drop vertex k+1 whenever k can see k+2 directly."""
    k = 0
    while k < len(path) - 2 and budget.left > 0:
        if segment_valid(space, path[k], path[k + 2], is_valid, step, budget):
            path = np.delete(path, k + 1, axis=0)
        else:
            k += 1
    return path
