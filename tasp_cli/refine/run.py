"""``tasp plan`` without --task-only, as one library call: load, refine, write a bundle.

Why a request object: the command stays thin (options -> PlanRequest -> run), and tests
and benchmarks call exactly what the CLI calls.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tasp_cli.errors import RefinementError, UserError
from tasp_cli.refine.settings import RefineSettings


@dataclass(frozen=True)
class PlanRequest:
    problem: Path
    out: Path | None
    settings: RefineSettings
    storyboard: bool = False


@dataclass
class PlanReport:
    bundle: Path
    summary: dict[str, Any]


def default_out(problem: Path) -> Path:
    return Path("out") / problem.stem


def run(req: PlanRequest, progress: Callable[[str], None] | None = None) -> PlanReport:
    """Plan and write the bundle; raise the UserError that maps to the exit code."""
    from tasp_cli.manifest.load import load_problem
    from tasp_cli.refine import prefetch

    t0 = time.perf_counter()
    lp = load_problem(req.problem)
    # The first task plan is searched (Fast Downward, in subprocesses) while the
    # geometric stack is imported and the world built: see refine/prefetch.py.
    first = prefetch.start(lp, req.settings.time_limit, initial_poses=req.settings.learning)
    from tasp_cli.refine import output
    from tasp_cli.refine.atam import refine_problem

    outcome = refine_problem(lp, req.settings, progress, first)
    if outcome.status != "solved":
        f = outcome.failure
        facts = "; ".join(str(x) for x in outcome.facts)
        err = RefinementError(
            "no task plan could be refined geometrically within the limits"
            + (f": {f.describe()}" if f else "")
            + (f" (learned: {facts})" if facts else "")
            + ("" if req.settings.learning else " [learning disabled: --no-learning]"))
        # the same as data, for --format json (docs/cli.md)
        err.data = {"status": "refinement_failed", "problem": lp.model.name,
                    "seed": req.settings.seed, "failure": f.to_json() if f else None,
                    "facts": [x.to_json() for x in outcome.facts],
                    "statistics": {**outcome.stats,
                                   "wall_s": round(time.perf_counter() - t0, 3)}}
        raise err
    if progress is not None:
        from tasp_cli.refine.output import replaced_places

        for r in replaced_places(outcome):
            why = (f"; the nominal pose collides with {', '.join(r['nominal_collides'])}"
                   if r["nominal_collides"] else "")
            progress(f"note: step {r['step']} stopped at ({_xy(r['used'])}), sampled from "
                     f"{r['by']}'s base envelope, not at place '{r['place']}''s nominal "
                     f"base pose ({_xy(r['nominal'])}){why}")
    extra: dict[str, bytes] = {}
    if req.storyboard:
        from tasp_cli.refine.output import build_plan
        from tasp_cli.refine.storyboard import storyboard_png

        t1 = time.perf_counter()
        extra["storyboard.png"] = storyboard_png(lp, build_plan(lp, outcome,
                                                                req.settings.seed))
        outcome.stats["storyboard_s"] = round(time.perf_counter() - t1, 3)
    out = req.out or default_out(req.problem)
    try:
        bundle = output.write(lp, outcome, req.settings, out, wall_s=time.perf_counter() - t0,
                              extra_files=extra)
    except FileExistsError as exc:
        raise UserError(f"refusing to write the bundle: {exc}") from None
    summary = {
        "status": "solved", "bundle": str(bundle), "problem": lp.model.name,
        "seed": req.settings.seed,
        "plan": [{"skill": s.skill, "args": list(s.args)} for s in outcome.plan],
        "length": len(outcome.plan),
        "facts": [f.to_json() for f in outcome.facts],
        "statistics": {**outcome.stats, "wall_s": round(time.perf_counter() - t0, 3)},
        "cost_curve": outcome.cost_curve,
    }
    return PlanReport(bundle, summary)


def _xy(pose: list[float]) -> str:
    return ", ".join(f"{v:.3g}" for v in pose)
