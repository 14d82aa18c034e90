"""What skills need of the problem's objects: named frames, releasable parts, static models.

A manifest says ``relative_to: $door, frame: handle``; only the problem says which
doors exist. Every object a parameter may be bound to (an object whose type is the
parameter's type or a subtype) must offer what the skill uses, or the planner
would ground the skill on it and fail far from the cause. Errors point at the
object and name the skill.

Frame resolution follows the world: a static model's ``frames`` override the
object's own while that model is current. A tip frame on an object the same skill
switches (``changes: [{model: $door, from: closed, to: open}]``) must exist in the
``from`` model, where the skill starts; otherwise in the object's frames or in at
least one model. A pose ``frame`` (an eraser in a drawer) must resolve in every
static model, since the object moves with it when the model changes.
"""

from __future__ import annotations

from typing import Any

from tasp_cli.manifest.check import known_types
from tasp_cli.manifest.common import is_param, param_name
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.manifest.messages import did_you_mean
from tasp_cli.manifest.model import ModelChange, ReleaseChange, Skill, TipTarget
from tasp_cli.manifest.names import is_subtype
from tasp_cli.manifest.problem import WorldObject
from tasp_cli.manifest.report import Reporter


def _all_frames(obj: WorldObject) -> set[str]:
    names = set(obj.frames)
    for model in (obj.models or {}).values():
        names |= set(model.frames)
    return names


def _has_frame(obj: WorldObject, frame: str, model: str | None) -> bool:
    if frame in obj.frames:
        return True
    models = obj.models or {}
    if model is not None:
        return model in models and frame in models[model].frames
    return any(frame in m.frames for m in models.values())


def _frame_path(r: Reporter, name: str, model: str | None) -> tuple[Any, ...]:
    """Where to point: the model's (or the object's) 'frames' key, else the nearest key."""
    base = ("objects", name, "models", model) if model is not None else ("objects", name)
    for path in ((*base, "frames"), base, ("objects", name)):
        if path in r.doc.key_positions:
            return path
    return ("objects", name)


def check_pose_frames(r: Reporter, lp: LoadedProblem) -> None:
    """``pose: {relative_to: c1, frame: drawer}``: c1 has the frame in every static model."""
    objects = lp.model.objects
    for name, obj in objects.items():
        frame, rel = obj.pose.frame, obj.pose.relative_to
        fp = ("objects", name, "pose", "frame")
        if frame is None:
            continue
        if rel == "world":
            r.error(fp, "bad-value", f"'frame: {frame}' needs 'relative_to' the object that has "
                    "the frame; the world has no named frames")
            continue
        target = objects.get(rel)
        if target is None:
            continue  # the unknown relative_to is reported already
        if frame in target.frames:
            continue
        models = target.models or {}
        lacking = [m for m, model in models.items() if frame not in model.frames]
        known = _all_frames(target)
        if not known:
            r.error(fp, "unknown-name", f"unknown frame '{frame}': '{rel}' defines no frames")
        elif not models or len(lacking) == len(models):
            r.unknown(fp, "frame", frame, known, suffix=f" of '{rel}'")
        elif lacking:
            r.error(fp, "missing-frame", f"frame '{frame}' of '{rel}' is missing in its static "
                    f"model{'s' if len(lacking) > 1 else ''} {', '.join(repr(x) for x in lacking)}"
                    f": '{name}' would have no pose once '{rel}' switches model")


def _bound(lp: LoadedProblem, skill: Skill, ref: str) -> list[tuple[str, WorldObject]]:
    """The world objects ``ref`` (a $param or an object name) may stand for."""
    objects = lp.model.objects
    if not is_param(ref):
        return [(ref, objects[ref])] if ref in objects else []
    ptype = skill.params.get(param_name(ref))
    types = known_types(lp.manifest.model)
    if ptype is None or ptype not in types:
        return []
    return [(n, o) for n, o in objects.items()
            if o.type and o.type in types and is_subtype(types, o.type, ptype)]


def _tips(tips: TipTarget | list[TipTarget] | None, where: str) -> list[tuple[str, TipTarget]]:
    if tips is None:
        return []
    if isinstance(tips, list):
        return [(f"{where}[{i}]", t) for i, t in enumerate(tips)]
    return [(where, tips)]


def check_skill_needs(r: Reporter, lp: LoadedProblem) -> None:
    for sname, skill in lp.manifest.model.skills.items():
        env = skill.envelope
        if env is None:
            continue
        switched = {ch.model: ch for ch in env.changes if isinstance(ch, ModelChange)}
        for i, ch in enumerate(env.changes):
            where = f"envelope.changes[{i}]"
            if isinstance(ch, ModelChange):
                _model_change(r, lp, sname, skill, ch, where)
            elif isinstance(ch, ReleaseChange):
                for oname, obj in _bound(lp, skill, ch.of):
                    if ch.release not in obj.parts:
                        path = ("objects", oname, "parts")
                        r.error(path if obj.parts else ("objects", oname), "missing-part",
                                f"'{oname}' has no part '{ch.release}'"
                                f"{did_you_mean(ch.release, obj.parts, known=0)}: skill "
                                f"'{sname}' releases it ({where}); declare it under 'parts'",
                                key=True)
        tips = (_tips(env.initiation.tip, "envelope.initiation.tip")
                + _tips(env.termination.tip, "envelope.termination.tip"))
        for where, tip in tips:
            start = where.startswith("envelope.initiation")
            if tip.frame and tip.relative_to not in ("world", "initiation"):
                change = switched.get(tip.relative_to)
                model = (change.from_ if start else change.to) if change else None
                for oname, obj in _bound(lp, skill, tip.relative_to):
                    _need_frame(r, oname, obj, tip.frame, model, f"skill '{sname}' "
                                f"{'starts' if start else 'ends'} with its tip at that frame "
                                f"({where})")
            if tip.tool:
                for oname, obj in _bound(lp, skill, tip.tool.object):
                    _need_frame(r, oname, obj, tip.tool.frame, None, f"skill '{sname}' "
                                f"positions it as a tool by that frame ({where}.tool)")


def _need_frame(r: Reporter, oname: str, obj: WorldObject, frame: str, model: str | None,
                why: str) -> None:
    if _has_frame(obj, frame, model):
        return
    if model is not None and obj.models and model not in obj.models:
        return  # the missing static model itself is reported by _model_change
    if model is not None and obj.models:
        in_model = f" in static model '{model}'"
        known = set(obj.frames) | set(obj.models[model].frames)
    else:
        model, in_model, known = None, "", _all_frames(obj)
    path = _frame_path(r, oname, model)
    r.error(path, "missing-frame", f"'{oname}' has no frame '{frame}'{in_model}"
            f"{did_you_mean(frame, known, known=0)}: {why}", key=True)


def _model_change(r: Reporter, lp: LoadedProblem, sname: str, skill: Skill, ch: ModelChange,
                  where: str) -> None:
    """An articulated object a skill switches must have both static models."""
    for oname, obj in _bound(lp, skill, ch.model):
        if not obj.models:
            r.error(("objects", oname), "not-articulated", f"'{oname}' has no static models: "
                    f"skill '{sname}' switches it from '{ch.from_}' to '{ch.to}' ({where}); "
                    "give it 'models' with both", key=True)
            continue
        for state in (ch.from_, ch.to):
            if state not in obj.models:
                r.error(("objects", oname, "models"), "missing-model",
                        f"skill '{sname}' switches '{oname}' from '{ch.from_}' to '{ch.to}', but "
                        f"it has no static model '{state}'"
                        f"{did_you_mean(state, obj.models, known=0)}", key=True)
