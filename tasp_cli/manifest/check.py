"""Cross-reference checks of a manifest: what pydantic cannot see on its own.

Types and their hierarchy, the shared PDDL namespace, predicate arity and argument
types, parameters used but not declared, URDF joints and links, named
configurations and gripper values within joint limits, files that must exist.
Each finding is a located Diagnostic with a "did you mean" where a name is unknown.
"""

from __future__ import annotations

import math
from typing import Any

from tasp_cli.errors import Diagnostic
from tasp_cli.manifest.check_robot import check_robot
from tasp_cli.manifest.common import is_param, param_name, param_ref
from tasp_cli.manifest.files import what_is
from tasp_cli.manifest.literals import Lit
from tasp_cli.manifest.load import LoadedManifest
from tasp_cli.manifest.messages import declared, plural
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
from tasp_cli.manifest.report import Reporter, file_problem, literal_offset
from tasp_cli.manifest.urdf import UrdfError, UrdfInfo, read_urdf

__all__ = ["Reporter", "check_manifest", "known_types", "literal_offset", "robot_urdf"]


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
    check_robot(r, lm, known_types(m))
    for sname, skill in m.skills.items():
        _check_skill(r, m, types, ("skills", sname), skill)
    return r.items


def known_types(m: Manifest) -> dict[str, str | None]:
    types: dict[str, str | None] = {"object": None}
    types.update({k: (v or "object") for k, v in m.types.items() if k != "object"})
    return types


def robot_urdf(lm: LoadedManifest) -> UrdfInfo | None:
    """The robot's URDF skeleton, or None when it is missing or unreadable (reported by
    check_manifest); cached by path and mtime, so the problem checks reuse it."""
    path = lm.resolve(lm.model.robot.urdf)
    if what_is(path) is not None:
        return None
    try:
        return read_urdf(path)
    except UrdfError:
        return None


def _check_types(r: Reporter, m: Manifest) -> dict[str, str | None]:
    types = known_types(m)
    for name, parent in m.types.items():
        if name == "object":
            if parent not in (None, "object"):
                r.error(("types", name), "bad-type", "'object' is the root type; it has no parent")
            continue
        if parent and parent not in types:
            r.unknown(("types", name), "parent type", parent, types)
    in_cycle: set[str] = set()
    for name in m.types:
        seen = [name]
        cur = name
        while (parent := types.get(cur)) and parent != "object" and parent in types:
            if parent in seen:
                cycle = seen[seen.index(parent):]
                if not in_cycle.intersection(cycle):
                    r.error(("types", name), "type-cycle",
                            "type hierarchy has a cycle: " + " -> ".join([*cycle, parent]))
                in_cycle.update(cycle)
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
            r.error(path, "name-clash", f"{kind} '{name}' clashes with {okind} "
                    f"'{opath[-1]}' (line {r.line_of(opath)}): types, predicates, skills and "
                    "objects share one lowercase PDDL namespace", key=True)
        else:
            owners[low] = (kind, path)


def _check_lits(r: Reporter, m: Manifest, types: dict[str, str | None], path: tuple[Any, ...],
                lits: list[Lit], params: dict[str, str]) -> None:
    for i, lit in enumerate(lits):
        lp = (*path, i)
        spec = literal_spec(r, m, lp, lit)
        if spec is None:
            continue
        for k, (arg, want) in enumerate(zip(lit.args, spec.args, strict=True)):
            off = literal_offset(r.doc, lp, lit, k)
            if not is_param(arg):
                r.error(lp, "constant-in-skill", f"'{arg}' is not a parameter: skill literals "
                        "use $params (object names belong in problems)", offset=off)
                continue
            name = param_name(arg)
            if name not in params:
                r.error(lp, "undeclared-param", undeclared(arg, params), offset=off)
                continue
            have = params[name]
            if have in types and want in types and not is_subtype(types, have, want):
                r.error(lp, "type-mismatch", f"'{lit.predicate}' expects a {want} as argument "
                        f"{k + 1}, but '{arg}' is a {have}", offset=off)


def literal_spec(r: Reporter, m: Manifest, path: tuple[Any, ...], lit: Lit) -> Any:
    """The predicate a literal names, with as many arguments as it declares; None (and
    the error reported at ``path``) when it is unknown or has another arity."""
    spec = m.predicate(lit.predicate)
    if spec is None:
        r.unknown(path, "predicate", lit.predicate, m.predicates,
                  offset=literal_offset(r.doc, path, lit, None))
        return None
    if len(lit.args) != len(spec.args):
        r.error(path, "wrong-arity", arity_message(lit, spec.args))
        return None
    return spec


def arity_message(lit: Lit, args: list[str]) -> str:
    """"'holding' takes 1 argument (movable), got 2"."""
    if not args:
        return f"'{lit.predicate}' takes no arguments, got {len(lit.args)}"
    return (f"'{lit.predicate}' takes {plural(len(args), 'argument')} ({', '.join(args)}), "
            f"got {len(lit.args)}")


def undeclared(ref: str, params: dict[str, str]) -> str:
    return (f"parameter '{ref}' is used but not declared in 'params'"
            f"{declared(ref, [param_ref(p) for p in params])}")


def _ref(r: Reporter, path: tuple[Any, ...], ref: str | None, params: dict[str, str],
         *, allow: tuple[str, ...] = ("world",)) -> None:
    if ref is None or ref in allow or not is_param(ref):
        return  # object names are checked against the problem
    if param_name(ref) not in params:
        r.error(path, "undeclared-param", undeclared(ref, params))


def _group(r: Reporter, m: Manifest, path: tuple[Any, ...], ref: str | None,
           params: dict[str, str]) -> None:
    if ref is None:
        return
    if is_param(ref):
        _ref(r, path, ref, params)
        return
    if ref not in m.robot.groups:
        r.unknown(path, "joint group", ref, m.robot.groups)


def _check_skill(r: Reporter, m: Manifest, types: dict[str, str | None],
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
        if not is_param(nav.to):
            r.error((*sp, "navigate", "to"), "bad-value", "'to' must be a parameter ($place)")
        spec = m.predicate(nav.at)
        if spec is None:
            r.unknown((*sp, "navigate", "at"), "predicate", nav.at, m.predicates)
        elif len(spec.args) != 1:
            r.error((*sp, "navigate", "at"), "wrong-arity", f"'{nav.at}' must take one "
                    f"argument (the place), takes {len(spec.args)}")
    if skill.envelope:
        _check_envelope(r, m, (*sp, "envelope"), skill, params)
    if skill.grasps:
        _ref(r, (*sp, "grasps", "object"), skill.grasps.object, params)
        _group(r, m, (*sp, "grasps", "group"), skill.grasps.group, params)
        if skill.grasps.approach:
            _nonzero(r, (*sp, "grasps", "approach", "direction"), skill.grasps.approach.direction,
                     "approach")
    if skill.head and skill.head.approach:
        _nonzero(r, (*sp, "head", "approach", "direction"), skill.head.approach.direction,
                 "approach")
    if skill.tail and skill.tail.retreat:
        _nonzero(r, (*sp, "tail", "retreat", "direction"), skill.tail.retreat.direction,
                 "retreat")
    if skill.tail and skill.tail.then and skill.tail.then not in m.robot.configurations:
        r.unknown((*sp, "tail", "then"), "configuration", skill.tail.then, m.robot.configurations)
    impl = skill.implementation
    bad = impl.trajectory and file_problem("trajectory file", impl.trajectory,
                                           r.doc.path.parent)
    if bad:
        r.error((*sp, "implementation", "trajectory"), *bad)


def _nonzero(r: Reporter, path: tuple[Any, ...], v: tuple[float, float, float],
             what: str) -> None:
    if math.sqrt(sum(x * x for x in v)) < 1e-9:
        r.error(path, "bad-value", f"{what} direction must not be zero")


def _check_envelope(r: Reporter, m: Manifest, ep: tuple[Any, ...], skill: Skill,
                    params: dict[str, str]) -> None:
    env = skill.envelope
    assert env is not None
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
    for g, c in (ini.configuration or {}).items():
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
        if tip.via and tip.relative_to != "initiation":
            r.error((*tp, "via"), "bad-value", "'via' is only meaningful in a termination "
                    "given 'relative_to: initiation'")
        if tip.frame and tip.relative_to in ("world", "initiation"):
            r.error((*tp, "frame"), "bad-value", f"'frame: {tip.frame}' needs 'relative_to' an "
                    f"object or $param: '{tip.relative_to}' has no named frames")
        _group(r, m, (*tp, "group"), tip.group, params)
        if tip.group is None and len(tipped) != 1:
            r.error(tp, "ambiguous-group", "this robot has "
                    f"{plural(len(tipped), 'group')} with a tip ({', '.join(tipped) or 'none'}): "
                    "say which with 'group'", key=True)
        if tip.tool:
            _ref(r, (*tp, "tool", "object"), tip.tool.object, params)
