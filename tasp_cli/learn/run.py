"""``tasp learn-envelope`` as one library call: read, check, learn, write, validate.

The learned snippet is validated before anything is written: the manifest with the
skill's envelope replaced by it is loaded with the same loader ``tasp validate``
uses. A snippet that does not validate is a bug in tasp (exit 1), never a file left
behind; bad input (no such skill, no demonstrations of it, arguments that are not the
skill's parameters, no successful run) is exit 2 with where and why.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tasp_cli.atomic import write_text_atomic
from tasp_cli.demos.format import Demonstration
from tasp_cli.demos.io import read_demos
from tasp_cli.errors import Diagnostic, InputError, InternalError, Location, did_you_mean
from tasp_cli.learn.learner import Learned, LearnSettings, learn
from tasp_cli.learn.snippet import envelope_lines, merge, snippet_text


@dataclass(frozen=True)
class LearnRequest:
    demos: list[Path]
    manifest: Path
    skill: str
    out: Path | None = None
    merge: bool = False
    settings: LearnSettings = field(default_factory=LearnSettings)


@dataclass
class LearnReport:
    learned: Learned
    snippet: str
    written: list[str]

    def to_json(self) -> dict[str, Any]:
        f = self.learned.fit
        tip = f.tip
        return {
            "skill": self.learned.skill, "demonstrations": self.learned.demos,
            "training": self.learned.train.to_json(),
            "held_out": self.learned.held_out.to_json(),
            "tip": None if tip is None else {
                "effector": tip.effector.label(), "reference": tip.reference.label(),
                "tol_xyz": round(tip.ball.tol_xyz, 5), "tol_rpy": round(tip.ball.tol_rpy, 5),
                "median_residual_m": round(tip.spread_m, 5),
                "median_residual_rad": round(tip.spread_rad, 5),
                "failures_shrunk_out": tip.shrunk_by},
            "base": None if f.base is None else {
                "relative_to": f.base.param,
                "lo": [round(float(v), 5) for v in f.base.box.lo],
                "hi": [round(float(v), 5) for v in f.base.box.hi],
                "failures_shrunk_out": f.base.shrunk_by},
            "sweep": None if f.sweep is None else {
                "boxes": len(f.sweep.boxes), "box_volume_m3": round(f.sweep.box_volume, 6),
                "obb_volume_m3": round(f.sweep.obb_volume, 6),
                "hull_volume_m3": round(f.sweep.hull_volume, 6)},
            "written": self.written,
        }


def _err(where: str, code: str, msg: str) -> InputError:
    return InputError([Diagnostic(Location(where), code, msg)])


def _demos_of(req: LearnRequest, params: list[str]) -> list[Demonstration]:
    every: list[tuple[Path, Demonstration]] = []
    for path in req.demos:
        every += [(path, d) for d in read_demos(path)]
    mine = [(p, d) for p, d in every if d.skill == req.skill]
    if not mine:
        names = sorted({d.skill for _, d in every})
        where = ", ".join(str(p) for p in req.demos)
        raise _err(where, "no-demonstrations", f"no demonstrations of skill '{req.skill}'"
                   + (f" (the files hold {', '.join(names)})" if names else " (no records)")
                   + did_you_mean(req.skill, names))
    for p, d in mine:
        if sorted(d.args) != sorted(params):
            raise _err(str(p), "demo-args", f"a demonstration of {req.skill} (source "
                       f"{d.source}) binds {sorted(d.args)}; the skill's parameters are "
                       f"{sorted(params)}")
    if not any(d.success for _, d in mine):
        raise _err(str(mine[0][0]), "no-successes", f"none of the {len(mine)} "
                   f"demonstrations of {req.skill} succeeded: an envelope is learned from "
                   "successful runs")
    return [d for _, d in mine]


def learn_envelope(req: LearnRequest) -> LearnReport:
    from tasp_cli.manifest.load import load_manifest
    from tasp_cli.manifest.yamlio import loads

    lm = load_manifest(req.manifest)
    skills = lm.model.skills
    if req.skill not in skills:
        raise InputError([Diagnostic(lm.doc.location(("skills",), key=True), "unknown-name",
                                     f"the manifest has no skill '{req.skill}'"
                                     + did_you_mean(req.skill, skills))])
    skill = skills[req.skill]
    if skill.navigate is not None:
        raise _err(str(req.manifest), "navigation-skill", f"{req.skill} is a navigation "
                   "skill: its goal is the place it goes to, there is no envelope to learn")
    params = list(skill.params)
    demos = _demos_of(req, params)
    groups = [g for g, spec in lm.model.robot.groups.items() if spec.tip]
    learned = learn(demos, req.skill, params, groups, req.settings)
    kept = dict(lm.doc.get(("skills", req.skill, "envelope"), None) or {})
    sources = [p.name for p in req.demos]
    text = snippet_text(learned, kept, len(groups) > 1, req.settings, sources)
    text_full = lm.doc.path.read_text(encoding="utf-8")
    skill_pos = lm.doc.key_positions.get(("skills", req.skill))
    env_pos = lm.doc.key_positions.get(("skills", req.skill, "envelope"))
    if skill_pos is None:
        raise InternalError(f"no source position for skill {req.skill}")
    merged = merge(text_full, skill_pos[0], env_pos[0] if env_pos else None, text)
    try:
        load_manifest(loads(merged, lm.doc.path))
    except InputError as exc:
        raise InternalError("the learned envelope does not validate (a bug in tasp):\n"
                            + str(exc) + "\n" + "\n".join(envelope_lines(learned, kept,
                                                                         len(groups) > 1))
                            ) from None
    written = []
    if req.out is not None:
        write_text_atomic(req.out, text)
        written.append(str(req.out))
    if req.merge:
        write_text_atomic(lm.doc.path, merged)
        written.append(str(lm.doc.path))
    return LearnReport(learned, text, written)
