"""The force-controlled wipe's loop state: where the arm is, how deep the tool is
commanded, and what the loop counted (steps in the force band, points missed, strokes
left out), with the figures and the reason a short coverage reports.

Why apart from ``force_control``: the counts are plain data that the outcome, the
failure message and the tests read; the wiper only updates them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class WipeLoop:
    """What the wipe's control loop holds and counts, and what it reports."""

    q: np.ndarray
    depth: float
    bias: float = 0.0          # the contact search's shift of the depth (m, + into it)
    steps: int = 0
    in_band: int = 0
    missed: int = 0
    out_run: int = 0           # control steps out of the band in a row
    reacquired: int = 0
    skipped: int = 0           # strokes left out (no way off or back onto the surface)
    blocked: int = 0           # IK solutions left out: they would hit something
    blocked_by: set[str] = field(default_factory=set)
    force_sum: float = 0.0
    covered: float = 0.0

    def shortfall(self) -> str:
        """Why the coverage stopped short, from what the loop counted."""
        loop = self
        parts = []
        if loop.skipped:
            parts.append(f"{loop.skipped} stroke(s) left out (the arm could not leave or "
                         "reach the surface there)")
        if loop.missed:
            blocked = (f", {loop.blocked} of them blocked by "
                       f"{', '.join(sorted(loop.blocked_by))}" if loop.blocked_by else "")
            parts.append(f"{loop.missed} point(s) out of the arm's reach{blocked}")
        n = max(1, loop.steps)
        if loop.in_band < n:
            parts.append(f"the force out of its band {1 - loop.in_band / n:.0%} of the time "
                         f"({loop.reacquired} re-acquisition(s))")
        return "; ".join(parts) or "the planned strokes do not cover enough of it"

    def data(self, rows: int) -> dict[str, Any]:
        """The figures the outcome reports."""
        n = max(1, self.steps)
        return {"coverage": round(self.covered, 3), "rows": rows,
                "mean_force": round(self.force_sum / n, 2),
                "in_band": round(self.in_band / n, 3), "missed": self.missed,
                "reacquired": self.reacquired, "skipped": self.skipped,
                "blocked": self.blocked, "blocked_by": sorted(self.blocked_by),
                "depth_bias": round(self.bias, 4)}
