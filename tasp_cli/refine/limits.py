"""``tasp inspect``'s limit check: every trajectory point within the robot's joint,
velocity and acceleration limits, and its times strictly increasing.

Why apart from the collision replay: it needs no physics world (the URDF read by
``manifest/urdf.py`` and the manifest's acceleration limits are enough), so it runs
first and names the first broken limit precisely: step, segment, point, joint, value
and limit. Between points the check uses the mean velocity and acceleration
(``dq/dt``, ``dv/dt``), so a bundle whose points were edited without their times (or
the reverse) fails too; the tolerance covers the bundle's rounding to 1e-6.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from tasp_cli.bundle.reader import Bundle

ROUNDING = 1e-6   # plan.json keeps six decimals
SLACK = 1e-6      # relative slack on every limit


def check_limits(b: Bundle, lp: Any) -> list[str]:
    """The first problem of each segment, at most one per segment, in plan order."""
    from tasp_cli.manifest.urdf import read_urdf

    robot = lp.manifest.model.robot
    info = read_urdf(lp.manifest.resolve(robot.urdf))
    out: list[str] = []
    for st in b.plan.steps:
        for seg in st.segments:
            where = f"step {st.index + 1} {st.skill}({', '.join(st.args)}), {seg.kind} segment"
            bad = _segment(seg, info, robot)
            if bad:
                out.append(f"{where}: {bad}")
    return out


def _segment(seg: Any, info: Any, robot: Any) -> str | None:
    names = list(seg.joint_names)
    unknown = [n for n in names if n not in info.joints or not info.joints[n].movable]
    if unknown:
        return f"names joints that are not movable URDF joints: {', '.join(unknown)}"
    if not seg.points:
        return None
    n = len(names)
    if any(len(p.positions) != n or len(p.velocities) != n or len(p.accelerations) != n
           for p in seg.points):
        return f"a point does not give {n} positions, velocities and accelerations"
    q = np.array([p.positions for p in seg.points], dtype=float)
    v = np.array([p.velocities for p in seg.points], dtype=float)
    a = np.array([p.accelerations for p in seg.points], dtype=float)
    t = np.array([p.time_from_start for p in seg.points], dtype=float)
    lo = np.array([info.joints[j].lower for j in names])
    hi = np.array([info.joints[j].upper for j in names])
    vmax = np.array([info.joints[j].velocity for j in names])
    amax = np.array([robot.acceleration_of(j) for j in names])
    if t[0] != 0.0 or np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1 if len(t) > 1 and t[0] == 0.0 else 0
        return f"time_from_start is not 0 then strictly increasing (point {k})"
    found = (_bound(q, lo, hi, names, "position", "joint limit")
             or _magnitude(v, vmax, names, "velocity", "URDF velocity limit")
             or _magnitude(a, amax, names, "acceleration", "manifest acceleration limit"))
    if found or len(t) < 2:
        return found
    dt = np.diff(t)[:, None]
    grace = 2 * ROUNDING / dt
    return (_magnitude(np.diff(q, axis=0) / dt, vmax, names, "mean velocity to the next "
                       "point", "URDF velocity limit", grace)
            or _magnitude(np.diff(v, axis=0) / dt, amax, names, "mean acceleration to the "
                          "next point", "manifest acceleration limit", grace))


def _bound(x: np.ndarray, lo: np.ndarray, hi: np.ndarray, names: list[str], what: str,
           limit: str) -> str | None:
    finite = np.isfinite(lo) & np.isfinite(hi)
    tol = ROUNDING + SLACK * np.where(finite, np.maximum(np.abs(lo), np.abs(hi)), 0.0)
    bad = (x < lo - tol) | (x > hi + tol)
    if not bad.any():
        return None
    k, j = (int(i) for i in np.argwhere(bad)[0])
    return (f"point {k}: joint '{names[j]}' {what} {x[k, j]:.6g} is outside its {limit} "
            f"[{lo[j]:.6g}, {hi[j]:.6g}]")


def _magnitude(x: np.ndarray, cap: np.ndarray, names: list[str], what: str, limit: str,
               grace: np.ndarray | float = 0.0) -> str | None:
    capped = np.where(np.isfinite(cap), cap, math.inf)
    bad = np.abs(x) > capped * (1 + SLACK) + ROUNDING + grace
    if not bad.any():
        return None
    k, j = (int(i) for i in np.argwhere(bad)[0])
    return (f"point {k}: joint '{names[j]}' {what} {x[k, j]:.6g} exceeds its {limit} "
            f"{cap[j]:.6g}")
