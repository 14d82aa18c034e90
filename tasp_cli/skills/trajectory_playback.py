"""The ``trajectory_playback`` skill class: an object-relative tool trajectory, replayed.

The black box is a recorded motion of the tip (or of a held tool's frame): waypoints
``path`` (metres) and an optional ``twist`` (radians about the frame's z axis, spread
along the path by length: the turn that unscrews a lid), given in the tool frame at
initiation (``frame: initiation``, the only frame supported). After a twist the hand
turns back where the path ends, as a hand unscrewing a lid re-grips, so the tool ends
oriented as it started (what the Open skill's termination envelope says). The playback
starts where the skill starts: offsets are taken relative to the first waypoint, so a
recording may begin anywhere. The motion comes from ``params`` or from a file in the manifest's
folder (``params.file``, or the manifest's ``implementation.trajectory``): JSON with
the same keys, or CSV rows ``x, y, z[, twist]``.

Why the initiation frame: the planner put the tool in the initiation envelope relative
to the object (the handle, the jar's mouth, the bread), so a trajectory relative to
that pose is relative to the object, wherever the object turned out to be.

The whole trajectory is planned before the tool moves (``tasp_cli.skills.playback_plan``:
IK waypoint by waypoint, seeded from the previous one, 1 cm and 0.05 rad apart, each
configuration checked for the arm meeting the robot itself; when that fails, from
another start inside the initiation envelope or with the arm's redundancy spent
elsewhere), then executed
kinematically, checked for collisions; the tool may touch the objects the step names,
and marks what it touches (butter on the bread). The step's model switches and
released parts happen at the end, for objects without a sim model (their static models
are all the simulation knows of them).
"""

from __future__ import annotations

import json

import numpy as np

from tasp_cli.skills.playback_plan import TOL, PlaybackPlanner
from tasp_cli.skills.protocol import SkillContext, SkillOutcome
from tasp_cli.world.transforms import pose_from

__all__ = ["TOL", "follow", "load_motion", "waypoints"]

def load_motion(ctx: SkillContext) -> tuple[np.ndarray, float]:
    """(path (N, 3), twist) from params or a trajectory file."""
    params = dict(ctx.params)
    name = params.get("file") or getattr(ctx, "trajectory", None)
    if name:
        path = ctx.resolve_file(str(name))
        if path.suffix.lower() == ".json":
            params.update(json.loads(path.read_text()))
        else:
            rows = [[float(v) for v in line.split(",")] for line in path.read_text().splitlines()
                    if line.strip() and not line.lstrip().startswith("#")]
            params["path"] = [r[:3] for r in rows]
            if rows and len(rows[-1]) > 3:
                params["twist"] = rows[-1][3]
    if "path" not in params:
        raise ValueError("trajectory playback needs 'path' (or a trajectory file)")
    pts = np.asarray(params["path"], dtype=float).reshape(-1, 3)
    return pts, float(params.get("twist", 0.0))


def waypoints(path: np.ndarray, twist: float, step: float = 0.01,
              turn: float = 0.05) -> list[tuple[np.ndarray, float]]:
    """(offset from the start, twist so far) every ``step`` m and ``turn`` rad."""
    rel = path - path[0]
    seg = np.linalg.norm(np.diff(rel, axis=0), axis=1)
    total = float(seg.sum())
    out: list[tuple[np.ndarray, float]] = [(rel[0], 0.0)]
    done = 0.0
    for i, length in enumerate(seg):
        share = abs(twist) * (length / total if total > 0 else 1.0 / len(seg))
        n = max(1, int(np.ceil(max(length / step, share / turn))))
        for k in range(1, n + 1):
            t = k / n
            s = (done + t * length) / total if total > 0 else (i + t) / len(seg)
            out.append((rel[i] + t * (rel[i + 1] - rel[i]), twist * s))
        done += float(length)
    if len(path) == 1 and twist:
        n = max(1, int(np.ceil(abs(twist) / turn)))
        out += [(rel[0], twist * k / n) for k in range(1, n + 1)]
    if twist:  # the hand turns back where the path ends (a hand unscrewing re-grips)
        n = max(1, int(np.ceil(abs(twist) / turn)))
        out += [(rel[-1], twist * (1 - k / n)) for k in range(1, n + 1)]
    return out


def follow(ctx: SkillContext) -> SkillOutcome:
    if ctx.group is None:
        return SkillOutcome.failure("trajectory playback needs an arm group")
    frame = ctx.params.get("frame", "initiation")
    if frame != "initiation":
        return SkillOutcome.failure(f"unsupported trajectory frame '{frame}' (use initiation)")
    try:
        path, twist = load_motion(ctx)
    except (OSError, ValueError) as exc:
        return SkillOutcome.failure(f"cannot read the trajectory: {exc}")
    group, tool = ctx.group, ctx.tool
    joints = ctx.joints(group)
    start = ctx.tool_pose(group, tool)
    held = {tool[0]} if tool else set()
    marks = [o for o in ctx.args.values() if o not in held and _touchable(ctx, o)]
    offsets = [pose_from(off.tolist(), [0.0, 0.0, angle])
               for off, angle in waypoints(path, twist)[1:]]
    term, term_tol = ctx.termination, getattr(ctx, "termination_tol", None)
    end = (term, *term_tol) if term is not None and term_tol is not None else None
    planner = PlaybackPlanner(ctx, group, tool, start, offsets, ctx.positions(joints), end)
    plan = planner.plan(getattr(ctx, "initiation", None))
    if not plan.ok:
        assert plan.failed is not None
        n = plan.failed - plan.lead + 1
        tried = f" ({planner.tried} other starts tried)" if planner.tried else ""
        why = f"waypoint {n} of the trajectory is out of reach" if plan.why == \
            "out of reach" else f"the trajectory {plan.why} at waypoint {n}"
        return SkillOutcome.failure(why + tried)
    q = ctx.positions(joints)
    coverage: dict[str, float] = {}
    for sol in plan.path:
        m = ctx.move(joints, np.array([q, sol]))
        if not m.ok:
            return SkillOutcome.failure(f"the trajectory {m.message}")
        q = sol
        if tool is not None:
            for obj in marks:
                coverage[obj] = ctx.mark_coverage(tool[0], obj)
    ctx.apply_changes(("model", "release"))
    data = {f"coverage_{o}": round(c, 3) for o, c in coverage.items()}
    if plan.lead:
        assert plan.start is not None
        data["start_moved_m"] = round(float(np.linalg.norm(plan.start[0] - start[0])), 4)
        data["lead_in"] = plan.lead
    return SkillOutcome.success("trajectory played back", **data)


def _touchable(ctx: SkillContext, name: str) -> bool:
    try:
        ctx.object_pose(name)
    except KeyError:
        return False
    return True
