"""``tasp inspect``: summarise a bundle and re-check it independently.

Three checks, each independent of how the plan was made:
1. hashes: every file listed in bundle.json, inputs included, is as written;
2. the task plan: plan.pddl re-validated against the bundle's own domain.pddl and
   problem.pddl by unified-planning's PlanValidator (not by tasp's simulator);
3. the limits: every trajectory point within the URDF's joint and velocity limits and
   the manifest's acceleration limits, times strictly increasing (``limits.py``);
4. the geometry: every trajectory re-checked for collisions in a fresh world built from
   the bundle's copy of the inputs, replaying the scene events between segments. A
   step may touch only what it names (its objects and what the robot holds).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tasp_cli.bundle.reader import Bundle, read_bundle
from tasp_cli.errors import Diagnostic, InputError, Location


@dataclass
class Report:
    summary: dict[str, Any]
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems

    def to_json(self) -> dict[str, Any]:
        """``tasp inspect``'s result document data: the summary and the problems."""
        return {**self.summary, "problems": self.problems}

    def headline(self, bundle: Path | str) -> str:
        return (f"bundle {bundle}: {len(self.summary['steps'])} steps, "
                f"{len(self.problems)} problem(s)")

    def lines(self, bundle: Path | str) -> list[str]:
        """The text report: the bundle, one line a step, the learned facts, the time
        spent per phase and the checks."""
        s = self.summary
        out = [f"bundle {bundle}: problem '{s['problem']}', {len(s['steps'])} steps, "
               f"seed {s['seed']}, tasp {s['tasp_version']}"]
        for st in s["steps"]:
            refined = (f"; refined in {st['refine_s']:.2f} s, {st['attempts']} attempt(s)"
                       if st.get("refine_s") is not None else "")
            out.append(f"  {st['step']:>2}. {st['skill']}({', '.join(st['args'])})"
                       f"  [{st['class']}; {' | '.join(st['segments'])}; "
                       f"{st['duration_s']:.1f} s{refined}]")
        out += [f"  learned: {f['fact']} (at step {f['found_at_step']}: {f['why']})"
                for f in s["facts"]]
        phases = s["statistics"].get("phases_s", {})
        if phases:
            out.append("  time: " + ", ".join(f"{k} {v:.2f} s" for k, v in phases.items())
                       + f"; wall {s['statistics'].get('wall_s', 0):.2f} s")
        out.append("  checks: " + ", ".join(f"{k} {v}" for k, v in s["checks"].items()))
        return out


def summarize(b: Bundle) -> dict[str, Any]:
    st = b.info.statistics
    facts = []
    if "facts.json" in b.info.files:
        import json

        facts = json.loads(b.read_bytes("facts.json"))
    steps = []
    timing = {p.get("step"): p for p in st.get("per_step", [])}
    for s in b.plan.steps:
        dur = sum(seg.points[-1].time_from_start for seg in s.segments if seg.points)
        steps.append({"step": s.index + 1, "skill": s.skill, "args": s.args,
                      "class": s.implementation.class_,
                      "segments": [seg.kind for seg in s.segments],
                      "duration_s": round(dur, 3),
                      "refine_s": timing.get(s.index + 1, {}).get("refine_s"),
                      "attempts": timing.get(s.index + 1, {}).get("attempts")})
    return {"problem": b.info.problem, "status": b.info.status, "seed": b.info.seed,
            "tasp_version": b.info.tasp_version, "steps": steps,
            "facts": [{"fact": _fact_text(f),
                       "why": f.get("provenance", {}).get("reason"),
                       "found_at_step": _one_based(f.get("provenance", {}).get("step"))}
                      for f in facts],
            "statistics": st, "cost": b.plan.cost}


def _fact_text(f: dict[str, Any]) -> str:
    from tasp_cli.symbolic.failure import FailureFact
    from tasp_cli.symbolic.obstruction import ObstructionFact

    if f.get("kind") == FailureFact.kind:
        return str(FailureFact.from_json(f))
    return str(ObstructionFact.from_json(f))


def _one_based(step: Any) -> int | None:
    return step + 1 if isinstance(step, int) else None


def check_task_plan(b: Bundle) -> list[str]:
    from tasp_cli.symbolic.upsafe import import_unified_planning

    import_unified_planning()
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.io import PDDLReader
    from unified_planning.plans import ActionInstance, SequentialPlan

    from tasp_cli.symbolic.pddl import environment, parse_plan

    env = environment()
    # parsed from the bundle's bytes: no copy of them is written anywhere
    problem = PDDLReader(env).parse_problem_string(b.read_bytes("domain.pddl").decode(),
                                                   b.read_bytes("problem.pddl").decode())
    steps = parse_plan(b.read_bytes("plan.pddl").decode())
    try:
        actions = [ActionInstance(problem.action(name), [problem.object(a) for a in args])
                   for name, args in steps]
    except Exception as exc:  # an action or object the PDDL does not define
        return [f"plan.pddl does not match the bundle's PDDL: {exc}"]
    with env.factory.PlanValidator(problem_kind=problem.kind) as validator:
        result = validator.validate(problem, SequentialPlan(actions, env))
    if result.status != ValidationResultStatus.VALID:
        return [f"plan.pddl is not a valid plan of domain.pddl/problem.pddl: {result.status}"]
    if len(steps) != len(b.plan.steps):
        return [f"plan.pddl has {len(steps)} steps, plan.json {len(b.plan.steps)}"]
    return []


def check_trajectories(b: Bundle, *, step: float = 0.01, lp: Any = None) -> list[str]:
    """Replay every segment in a fresh world from the bundle's inputs; report collisions."""
    from tasp_cli.world.scene import World

    lp = lp if lp is not None else load_inputs(b)
    out: list[str] = []
    with World.from_problem(lp) as w:
        names = set(w.object_names())
        for st in b.plan.steps:
            named = {a for a in st.args if a in names}
            grazable = w.supports(frozenset(named))   # once a step, as simulation does
            for k, seg in enumerate(st.segments):
                bad = _check_segment(w, seg, frozenset(named | set(w.attached())), step,
                                     grazable)
                if bad is not None:
                    out.append(f"step {st.index + 1} {st.skill}({', '.join(st.args)}), "
                               f"{seg.kind} segment: collides with {', '.join(bad[1])} "
                               f"at waypoint {bad[0]}")
                    return out
                for ev in st.events:
                    if ev.after == k:
                        w.apply_event(ev)
    return out


def _check_segment(w: Any, seg: Any, allowed: frozenset[str], step: float,
                   grazable: frozenset[str]) -> tuple[int, list[str]] | None:
    """A bundle segment re-checked densely in the fresh world (world/pathcheck.py):
    the robot and what it holds may touch the step's objects, and what it holds may
    graze what they stand on (``grazable``), as planning and simulation allow."""
    from tasp_cli.world.pathcheck import check_path

    pts = np.array([p.positions for p in seg.points], dtype=float)
    return check_path(w, list(seg.joint_names), pts, allowed, step=step, grazable=grazable)


def load_inputs(b: Bundle) -> Any:
    """The bundle's problem, loaded confined to it, its references checked."""
    from tasp_cli.manifest.references import load_confined

    lp, refs = load_confined(b.path(b.input_path("problem")), b.root,
                             [st.implementation.params for st in b.plan.steps])
    b.check_references(refs)
    return lp


def inspect(path: str | Path, *, geometry: bool = True) -> Report:
    """Read (hashes verified: a mismatch raises InputError), summarise and re-check."""
    b = read_bundle(path)
    lp = load_inputs(b)   # every input reference inside the bundle, before any check
    from tasp_cli.refine.limits import check_limits

    report = Report(summarize(b))
    report.problems += check_task_plan(b)
    task_ok = not report.problems
    limits = check_limits(b, lp)
    report.problems += limits
    collisions = check_trajectories(b, lp=lp) if geometry else []
    report.problems += collisions
    report.summary["checks"] = {
        "hashes": "ok", "task_plan": "ok" if task_ok else "failed",
        "limits": "ok" if not limits else "failed",
        "trajectories": "skipped" if not geometry else ("ok" if not collisions else "failed")}
    return report


def raise_if_bad(path: str | Path, report: Report) -> None:
    if report.problems:
        raise InputError([Diagnostic(Location(str(path)), "bundle-invalid", p)
                          for p in report.problems])
