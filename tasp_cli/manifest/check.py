"""Cross-reference checks of a manifest: what pydantic cannot see on its own.

Types and their hierarchy, the shared PDDL namespace, predicate arity and argument
types, parameters used but not declared, URDF joints and links, named
configurations within joint limits, files that must exist. Each finding is a
located Diagnostic with a "did you mean" where a name is unknown.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from tasp_cli.errors import Diagnostic, did_you_mean
from tasp_cli.manifest.literals import Lit
from tasp_cli.manifest.load import LoadedManifest
from tasp_cli.manifest.model import (
    AttachChange,
    DetachChange,
    Manifest,
    ModelChange,
    PlanarBase,
    ReleaseChange,
    Skill,
    TipTarget,
)
from tasp_cli.manifest.names import RESERVED, is_subtype
from tasp_cli.manifest.urdf import UrdfError, UrdfInfo, read_urdf
from tasp_cli.manifest.yamlio import Document


class Reporter:
    """Collects diagnostics located in one document."""

    def __init__(self, doc: Document) -> None:
        self.doc = doc
        self.items: list[Diagnostic] = []

    def error(self, path: Iterable[Any], code: str, message: str, *, key: bool = False,
              offset: int = 0) -> None:
        self.items.append(Diagnostic(self.doc.location(tuple(path), key=key, offset=offset),
                                     code, message))

    def unknown(self, path: Iterable[Any], what: str, name: str, known: Iterable[str],
                *, key: bool = False, offset: int = 0) -> None:
        self.error(path, "unknown-name", f"unknown {what} '{name}'{did_you_mean(name, known)}",
                   key=key, offset=offset)


def literal_offset(doc: Document, path: tuple[Any, ...], lit: Lit, arg: int | None) -> int:
    """Column offset of the predicate (arg None) or of argument ``arg`` inside the string."""
    text = doc.get(path)
    if not isinstance(text, str):
        return 0
    if arg is None:
        return max(text.find(lit.predicate), 0)
    start = text.find("(")
    for i, a in enumerate(lit.args):
        start = text.find(a, start + 1)
        if i == arg:
            return max(start, 0)
    return 0


def check_manifest(lm: LoadedManifest) -> list[Diagnostic]:
    r = Reporter(lm.doc)
    m = lm.model
    types = _check_types(r, m)
    _check_namespace(r, m)
    for pname, spec in m.predicates.items():
        args = spec if isinstance(spec, list) else spec.args
        for i, t in enumerate(args):
            if t not in types:
                path = ("predicates", pname, i) if isinstance(spec, list) else (
                    "predicates", pname, "args", i)
                r.unknown(path, "type", t, types)
    urdf = _check_robot(r, lm)
    for sname, skill in m.skills.items():
        _check_skill(r, m, types, urdf, ("skills", sname), skill)
    return r.items


def known_types(m: Manifest) -> dict[str, str | None]:
    types: dict[str, str | None] = {"object": None}
    types.update({k: (v or "object") for k, v in m.types.items() if k != "object"})
    return types


def _check_types(r: Reporter, m: Manifest) -> dict[str, str | None]:
    types = known_types(m)
    for name, parent in m.types.items():
        if name == "object":
            if parent not in (None, "object"):
                r.error(("types", name), "bad-type", "'object' is the root type; it has no parent")
            continue
        if parent and parent not in types:
            r.unknown(("types", name), "parent type", parent, types)
    for name in m.types:
        seen = [name]
        cur = name
        while (parent := types.get(cur)) and parent != "object" and parent in types:
            if parent in seen:
                r.error(("types", name), "type-cycle",
                        "type hierarchy has a cycle: " + " -> ".join([*seen, parent]))
                break
            seen.append(parent)
            cur = parent
    return types


def _check_namespace(r: Reporter, m: Manifest) -> None:
    """Types, predicates and skills share one lowercase PDDL namespace."""
    owners: dict[str, tuple[str, tuple[Any, ...]]] = {}
    entries: list[tuple[str, str, tuple[Any, ...]]] = []
    entries += [("type", t, ("types", t)) for t in m.types if t != "object"]
    entries += [("predicate", p, ("predicates", p)) for p in m.predicates]
    entries += [("skill", s, ("skills", s)) for s in m.skills]
    for kind, name, path in entries:
        low = name.lower()
        if low in RESERVED:
            r.error(path, "reserved-name", f"'{name}' is a reserved word in PDDL; choose "
                    "another name", key=True)
            continue
        if low in owners:
            okind, opath = owners[low]
            line = r.doc.location(opath, key=True).line
            r.error(path, "name-clash", f"{kind} '{name}' clashes with {okind} "
                    f"'{opath[-1]}' (line {line}): types, predicates, skills and objects share "
                    "one lowercase PDDL namespace", key=True)
        else:
            owners[low] = (kind, path)


def _check_robot(r: Reporter, lm: LoadedManifest) -> UrdfInfo | None:
    robot = lm.model.robot
    urdf_path = lm.resolve(robot.urdf)
    if not urdf_path.is_file():
        r.error(("robot", "urdf"), "file-not-found", f"URDF file '{robot.urdf}' not found "
                f"(looked in {urdf_path.parent})")
        info = None
    else:
        try:
            info = read_urdf(urdf_path)
        except UrdfError as exc:
            r.error(("robot", "urdf"), "bad-urdf", f"{robot.urdf}: {exc}")
            info = None
    types = known_types(lm.model)
    joints: dict[str, Any] = info.joints if info else {}
    movable = info.movable_joints() if info else []

    def joint(path: tuple[Any, ...], name: str) -> None:
        if info is None:
            return
        if name not in joints:
            r.unknown(path, "URDF joint", name, movable)
        elif not joints[name].movable:
            r.error(path, "fixed-joint", f"joint '{name}' is {joints[name].type} in the URDF, "
                    "not movable")

    if isinstance(robot.base, PlanarBase):
        for i, name in enumerate(robot.base.joints):
            joint(("robot", "base", "joints", i), name)
            want = ("prismatic",) if i < 2 else ("revolute", "continuous")
            if info and name in joints and joints[name].movable and joints[name].type not in want:
                r.error(("robot", "base", "joints", i), "bad-joint",
                        f"planar base joint {i + 1} ('{name}') must be {' or '.join(want)}, "
                        f"is {joints[name].type}")
    for gname, group in robot.groups.items():
        gp = ("robot", "groups", gname)
        for i, name in enumerate(group.joints):
            joint((*gp, "joints", i), name)
        if group.tip and info and group.tip not in info.links:
            r.unknown((*gp, "tip"), "URDF link", group.tip, info.links)
        if group.gripper:
            for i, name in enumerate(group.gripper.joints):
                joint((*gp, "gripper", "joints", i), name)
        if group.type and group.type not in types:
            r.unknown((*gp, "type"), "type", group.type, types)
    for cname, groups in robot.configurations.items():
        for gname, values in groups.items():
            cp = ("robot", "configurations", cname, gname)
            group = robot.groups.get(gname)
            if group is None:
                r.unknown(cp, "joint group", gname, robot.groups, key=True)
                continue
            if len(values) != len(group.joints):
                r.error(cp, "bad-length", f"configuration '{cname}' gives {len(values)} values "
                        f"for group '{gname}', which has {len(group.joints)} joints")
                continue
            for i, (jn, v) in enumerate(zip(group.joints, values, strict=True)):
                j = joints.get(jn)
                if j and j.movable and not (j.lower - 1e-6 <= v <= j.upper + 1e-6):
                    r.error((*cp, i), "out-of-limits", f"{v} is outside the limits of joint "
                            f"'{jn}' [{j.lower:g}, {j.upper:g}]")
    if info:
        for i, pair in enumerate(robot.allowed_contacts):
            for k, link in enumerate(pair):
                if link not in info.links:
                    r.unknown(("robot", "allowed_contacts", i, k), "URDF link", link, info.links)
    return info


def _check_lits(r: Reporter, m: Manifest, types: dict[str, str | None], path: tuple[Any, ...],
                lits: list[Lit], params: dict[str, str]) -> None:
    for i, lit in enumerate(lits):
        lp = (*path, i)
        spec = m.predicate(lit.predicate)
        if spec is None:
            r.unknown(lp, "predicate", lit.predicate, m.predicates,
                      offset=literal_offset(r.doc, lp, lit, None))
            continue
        if len(lit.args) != len(spec.args):
            r.error(lp, "wrong-arity", f"'{lit.predicate}' takes {len(spec.args)} argument(s) "
                    f"({', '.join(spec.args) or 'none'}), got {len(lit.args)}")
            continue
        for k, (arg, want) in enumerate(zip(lit.args, spec.args, strict=True)):
            off = literal_offset(r.doc, lp, lit, k)
            if not arg.startswith("?"):
                r.error(lp, "constant-in-skill", f"'{arg}' is not a parameter: skill literals "
                        "use ?params (object names belong in problems)", offset=off)
                continue
            name = arg[1:]
            if name not in params:
                r.error(lp, "undeclared-param", f"parameter '{arg}' is used but not declared in "
                        f"'params'{did_you_mean(name, params)}", offset=off)
                continue
            have = params[name]
            if have in types and want in types and not is_subtype(types, have, want):
                r.error(lp, "type-mismatch", f"'{lit.predicate}' expects a {want} as argument "
                        f"{k + 1}, but '{arg}' is a {have}", offset=off)


def _ref(r: Reporter, path: tuple[Any, ...], ref: str | None, params: dict[str, str],
         *, allow: tuple[str, ...] = ("world",)) -> None:
    if ref is None or ref in allow or not ref.startswith("?"):
        return  # object names are checked against the problem
    if ref[1:] not in params:
        r.error(path, "undeclared-param", f"parameter '{ref}' is used but not declared in "
                f"'params'{did_you_mean(ref[1:], params)}")


def _group(r: Reporter, m: Manifest, path: tuple[Any, ...], ref: str | None,
           params: dict[str, str]) -> None:
    if ref is None:
        return
    if ref.startswith("?"):
        _ref(r, path, ref, params)
        return
    if ref not in m.robot.groups:
        r.unknown(path, "joint group", ref, m.robot.groups)


def _check_skill(r: Reporter, m: Manifest, types: dict[str, str | None], urdf: UrdfInfo | None,
                 sp: tuple[Any, ...], skill: Skill) -> None:
    params = dict(skill.params)
    for pname, ptype in params.items():
        if ptype not in types:
            r.unknown((*sp, "params", pname), "type", ptype, types)
    _check_lits(r, m, types, (*sp, "pre"), skill.pre, params)
    _check_lits(r, m, types, (*sp, "effects"), skill.effects, params)
    if skill.navigate:
        nav = skill.navigate
        _ref(r, (*sp, "navigate", "to"), nav.to, params)
        if not nav.to.startswith("?"):
            r.error((*sp, "navigate", "to"), "bad-value", "'to' must be a parameter (?place)")
        spec = m.predicate(nav.at)
        if spec is None:
            r.unknown((*sp, "navigate", "at"), "predicate", nav.at, m.predicates)
        elif len(spec.args) != 1:
            r.error((*sp, "navigate", "at"), "wrong-arity", f"'{nav.at}' must take one "
                    f"argument (the place), takes {len(spec.args)}")
    env = skill.envelope
    if env:
        ep = (*sp, "envelope")
        ini = env.initiation
        if ini.base:
            _ref(r, (*ep, "initiation", "base", "relative_to"), ini.base.relative_to, params)
            yaw = ini.base.yaw
            if not isinstance(yaw, tuple):
                _ref(r, (*ep, "initiation", "base", "yaw", "face"), yaw.face, params)
            if not isinstance(m.robot.base, PlanarBase):
                r.error((*ep, "initiation", "base"), "fixed-base", "a base region needs a robot "
                        "with a planar base; this robot's base is fixed")
        for part, tips in (("initiation", ini.tip), ("termination", env.termination.tip)):
            _check_tips(r, m, (*ep, part, "tip"), tips, params, part == "termination")
        if ini.configuration:
            for g, c in ini.configuration.items():
                if g not in m.robot.groups:
                    r.unknown((*ep, "initiation", "configuration", g), "joint group", g,
                              m.robot.groups, key=True)
                if c not in m.robot.configurations:
                    r.unknown((*ep, "initiation", "configuration", g), "configuration", c,
                              m.robot.configurations)
        term_base = env.termination.base
        if term_base is not None and hasattr(term_base, "relative_to"):
            _ref(r, (*ep, "termination", "base", "relative_to"), term_base.relative_to, params)
        for i, box in enumerate(env.sweep):
            _ref(r, (*ep, "sweep", i, "relative_to"), box.relative_to, params,
                 allow=("world", "initiation"))
        for i, ch in enumerate(env.changes):
            cp = (*ep, "changes", i)
            if isinstance(ch, ModelChange):
                _ref(r, (*cp, "model"), ch.model, params)
                if ch.from_ == ch.to:
                    r.error((*cp, "to"), "bad-value", f"model change from '{ch.from_}' to itself")
            elif isinstance(ch, AttachChange):
                _ref(r, (*cp, "attach"), ch.attach, params)
                _group(r, m, (*cp, "group"), ch.group, params)
            elif isinstance(ch, DetachChange):
                _ref(r, (*cp, "detach"), ch.detach, params)
                _ref(r, (*cp, "onto"), ch.onto, params)
            elif isinstance(ch, ReleaseChange):
                _ref(r, (*cp, "of"), ch.of, params)
                _ref(r, (*cp, "to", "relative_to"), ch.to.relative_to, params)
    if skill.grasps:
        _ref(r, (*sp, "grasps", "object"), skill.grasps.object, params)
        _group(r, m, (*sp, "grasps", "group"), skill.grasps.group, params)
        if skill.grasps.approach and _norm(skill.grasps.approach.direction) < 1e-9:
            r.error((*sp, "grasps", "approach", "direction"), "bad-value",
                    "approach direction must not be zero")
    if skill.tail and skill.tail.then and skill.tail.then not in m.robot.configurations:
        r.unknown((*sp, "tail", "then"), "configuration", skill.tail.then, m.robot.configurations)
    impl = skill.implementation
    if impl.trajectory:
        # relative to the manifest file
        base = r.doc.path.parent
        if not (base / impl.trajectory).is_file():
            r.error((*sp, "implementation", "trajectory"), "file-not-found",
                    f"trajectory file '{impl.trajectory}' not found")


def _norm(v: tuple[float, float, float]) -> float:
    return math.sqrt(sum(x * x for x in v))


def _check_tips(r: Reporter, m: Manifest, path: tuple[Any, ...],
                tips: TipTarget | list[TipTarget] | None, params: dict[str, str],
                termination: bool) -> None:
    if tips is None:
        return
    items = tips if isinstance(tips, list) else [tips]
    tipped = [g for g, grp in m.robot.groups.items() if grp.tip]
    for i, tip in enumerate(items):
        tp = (*path, i) if isinstance(tips, list) else path
        allow = ("world", "initiation") if termination else ("world",)
        if tip.relative_to == "initiation" and not termination:
            r.error((*tp, "relative_to"), "bad-value", "'relative_to: initiation' is only "
                    "meaningful in a termination")
        _ref(r, (*tp, "relative_to"), tip.relative_to, params, allow=allow)
        _group(r, m, (*tp, "group"), tip.group, params)
        if tip.group is None and len(tipped) != 1:
            r.error(tp, "ambiguous-group", "this robot has "
                    f"{len(tipped)} groups with a tip ({', '.join(tipped) or 'none'}): say "
                    "which with 'group'", key=True)
        if tip.tool:
            _ref(r, (*tp, "tool", "object"), tip.tool.object, params)
