"""``tasp view BUNDLE -o FILE [--report JSON]``: the library entry behind the command."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tasp_cli.errors import Diagnostic, InputError, Location


@dataclass(frozen=True)
class ViewRequest:
    bundle: Path
    out: Path
    report: Path | None = None


def write_view(req: ViewRequest) -> dict[str, Any]:
    """Read (hashes verified), sample, write the page atomically; what was written."""
    from tasp_cli.atomic import write_text_atomic
    from tasp_cli.bundle.reader import read_bundle
    from tasp_cli.refine.verify import load_inputs, summarize
    from tasp_cli.view.page import render_page
    from tasp_cli.view.report import read_report
    from tasp_cli.view.timeline import build

    if req.out.is_dir():
        raise InputError([Diagnostic(Location(str(req.out)), "bad-output",
                                     "-o names a folder: give the HTML file to write")])
    b = read_bundle(req.bundle)
    lp = load_inputs(b)
    report = read_report(req.report, b.plan) if req.report is not None else None
    scene, timeline = build(lp, b.plan)
    summary = summarize(b)
    objects = {n["owner"] for n in scene["nodes"]} - {b.plan.robot}
    steps = []
    for st, tl in zip(b.plan.steps, timeline["steps"], strict=True):
        entry = {"step": st.index + 1, "skill": st.skill, "args": list(st.args),
                 "class": st.implementation.class_, **tl}
        if report is not None and st.index < len(report["steps"]):
            entry.update(report["steps"][st.index])
        steps.append(entry)
    facts = [{"text": f["fact"], "found_at_step": f["found_at_step"], "why": f["why"],
              "objects": _named_objects(raw, objects)}
             for f, raw in zip(summary["facts"], _facts_file(b), strict=True)]
    data = {"problem": b.info.problem, "robot": b.plan.robot, "seed": b.info.seed,
            "tasp_version": b.info.tasp_version, "duration": timeline["duration"],
            "steps": steps, "facts": facts, "scene": scene,
            "report": None if report is None else
            {k: report[k] for k in ("status", "failed_step", "message")}}
    html = render_page(data)
    write_text_atomic(req.out, html)
    return {"bundle": str(req.bundle), "out": str(req.out), "bytes": len(html.encode()),
            "steps": len(steps), "samples": len(scene["times"]),
            "duration_s": timeline["duration"], "facts": len(facts),
            "failed_step": None if report is None else report["failed_step"]}


def _facts_file(b: Any) -> list[dict[str, Any]]:
    """facts.json as refine.verify.summarize reads it (the same facts, in its order)."""
    import json

    return json.loads(b.read_bytes("facts.json")) if "facts.json" in b.info.files else []


def _named_objects(fact: dict[str, Any], objects: set[str]) -> list[str]:
    """The world objects a fact names: its obstructer first, then its arguments and
    conditions' arguments, each once."""
    names: list[str] = []
    if isinstance(fact.get("obstructer"), str):
        names.append(fact["obstructer"])
    names += [a for a in fact.get("args", []) if isinstance(a, str)]
    for cond in fact.get("conditions", []):
        names += [a for a in cond[1:] if isinstance(a, str)]
    return [n for n in dict.fromkeys(names) if n in objects]
