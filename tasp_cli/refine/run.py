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
    #: replace a bundle at ``out`` even if it holds files it does not list
    force: bool = False


@dataclass
class PlanReport:
    bundle: Path
    summary: dict[str, Any]


def default_out(problem: Path) -> Path:
    return Path("out") / problem.stem


def run(req: PlanRequest, progress: Callable[[str], None] | None = None) -> PlanReport:
    """Plan and write the bundle; raise the UserError that maps to the exit code."""
    from tasp_cli.bundle.target import check_target
    from tasp_cli.manifest.load import load_problem
    from tasp_cli.refine import prefetch
    from tasp_cli.symbolic.solve import check_planner

    t0 = time.perf_counter()
    check_planner(req.settings.planner)         # before any work: a typo is exit 2
    # Before any work: an output that may not be replaced is refused now, not after
    # seconds of planning (and is checked again when the bundle is swapped in).
    out = req.out or default_out(req.problem)
    check_target(out, force=req.force)
    lp = load_problem(req.problem)
    # The first task plan is searched (Fast Downward, in subprocesses) while the
    # geometric stack is imported and the world built: see refine/prefetch.py.
    limit, since = req.settings.time_limit, req.settings.clock_start
    if limit is not None and since is not None:
        limit = max(limit - (time.perf_counter() - since), 1e-3)
    first = prefetch.start(lp, limit, initial_poses=req.settings.learning,
                           planner=req.settings.planner)
    from tasp_cli.refine import output
    from tasp_cli.refine.atam import OutcomeStatus, refine_problem

    outcome = refine_problem(lp, req.settings, progress, first)
    if outcome.status is not OutcomeStatus.SOLVED:
        raise _refinement_error(outcome, req, t0)
    if progress is not None:
        _note_replaced(outcome, progress)
    extra: dict[str, bytes] = {}
    if req.storyboard:
        from tasp_cli.refine.output import build_plan
        from tasp_cli.refine.storyboard import storyboard_png

        t1 = time.perf_counter()
        extra["storyboard.png"] = storyboard_png(lp, build_plan(lp, outcome,
                                                                req.settings.seed))
        outcome.stats["storyboard_s"] = round(time.perf_counter() - t1, 3)
    from tasp_cli import hardstop

    try:
        with hardstop.critical():   # the time limit's hard stop waits for the bundle
            bundle = output.write(lp, outcome, req.settings, out,
                                  wall_s=time.perf_counter() - t0, extra_files=extra,
                                  force=req.force)
            hardstop.disarm()       # written: the run succeeded, whatever the clock says
    except OSError as exc:  # the parent vanished, the disk is full...
        raise UserError(f"cannot write the bundle to {out}: {exc}") from None
    summary = {
        "task_only": False, "bundle": str(bundle), "problem": lp.model.name,
        "seed": req.settings.seed,
        "plan": [{"step": i, "skill": s.skill, "args": list(s.args)}
                 for i, s in enumerate(outcome.plan, 1)],
        "length": len(outcome.plan),
        "facts": [_fact_json(f) for f in outcome.facts],
        "statistics": {**outcome.stats, "wall_s": round(time.perf_counter() - t0, 3)},
        "cost_curve": outcome.cost_curve,
    }
    return PlanReport(bundle, summary)


def _refinement_error(outcome: Any, req: PlanRequest, t0: float) -> RefinementError:
    """Exit 4: the failed step, the skill, the blamed objects and what was learned."""
    f = outcome.failure
    facts = "; ".join(str(x) for x in outcome.facts)
    err = RefinementError(
        "no task plan could be refined geometrically within the limits"
        + (f": {f.describe()}" if f else "")
        + (f" (learned: {facts})" if facts else "")
        + ("" if req.settings.learning else " [learning disabled: --no-learning]"))
    err.details = {"step": f.step + 1 if f else None, "skill": f.skill if f else None,
                   "args": list(f.args) if f else [], "reason": f.reason if f else "",
                   "blamed": list(f.blamed) if f else [],
                   "fixed": list(f.fixed) if f else [],
                   "diagnosis": f.diagnosis if f else {},
                   "facts": [_fact_json(x) for x in outcome.facts],
                   "learning": req.settings.learning,
                   "statistics": {**outcome.stats,
                                  "wall_s": round(time.perf_counter() - t0, 3)}}
    return err


def _note_replaced(outcome: Any, progress: Callable[[str], None]) -> None:
    """A note for each navigation that stopped away from its place's nominal base pose."""
    from tasp_cli.refine.output import replaced_places

    for r in replaced_places(outcome):
        why = (f"; the nominal pose collides with {', '.join(r['nominal_collides'])}"
               if r["nominal_collides"] else "")
        progress(f"note: step {r['step']} stopped at ({_xy(r['used'])}), sampled from "
                 f"{r['by']}'s base envelope, not at place '{r['place']}''s nominal "
                 f"base pose ({_xy(r['nominal'])}){why}")


def _fact_json(fact: Any) -> dict[str, Any]:
    """A learned fact as facts.json holds it, but with the step it was found at counted
    from 1 (``found_at_step``, the step of ``provenance.plan``), as messages count."""
    out = fact.to_json()
    prov = dict(out.pop("provenance", {}))
    step = prov.pop("step", None)
    out["found_at_step"] = step + 1 if isinstance(step, int) else None
    return {**out, "provenance": prov}


def _xy(pose: list[float]) -> str:
    return ", ".join(f"{v:.3g}" for v in pose)
