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
from tasp_cli.manifest.report import Reporter, check_limits, file_problem, literal_offset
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
    _check_robot(r, lm)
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


def _check_robot(r: Reporter, lm: LoadedManifest) -> UrdfInfo | None:
    robot = lm.model.robot
    urdf_path = lm.resolve(robot.urdf)
    info: UrdfInfo | None = None
    bad = file_problem("URDF file", robot.urdf, lm.base_dir)
    if bad is not None:
        r.error(("robot", "urdf"), *bad)
    else:
        try:
            info = read_urdf(urdf_path)
        except UrdfError as exc:
            r.error(("robot", "urdf"), "bad-urdf", f"{robot.urdf}: {exc}")
    types = known_types(lm.model)
    joints: dict[str, Any] = info.joints if info else {}
    owner: dict[str, tuple[str, tuple[Any, ...]]] = {}

    def joint(path: tuple[Any, ...], name: str, user: str) -> None:
        if name in owner:
            first, fpath = owner[name]
            r.error(path, "duplicate-joint", f"joint '{name}' is already used by {first} "
                    f"(line {r.line_of(fpath)}): a joint belongs to one group")
            return
        owner[name] = (user, path)
        if info is None:
            return
        if name not in joints:
            r.unknown(path, "URDF joint", name, info.movable_joints())
        elif not joints[name].movable:
            r.error(path, "fixed-joint", f"joint '{name}' is {joints[name].type} in the URDF, "
                    "not movable")

    if isinstance(robot.base, PlanarBase):
        for i, name in enumerate(robot.base.joints):
            joint(("robot", "base", "joints", i), name, "the planar base")
            want = ("prismatic",) if i < 2 else ("revolute", "continuous")
            if info and name in joints and joints[name].movable and joints[name].type not in want:
                r.error(("robot", "base", "joints", i), "bad-joint",
                        f"planar base joint {i + 1} ('{name}') must be {' or '.join(want)}, "
                        f"is {joints[name].type}")
            elif i == 2 and info and name in joints and joints[name].type == "revolute":
                r.warn(("robot", "base", "joints", i), "base-yaw-revolute",
                       f"the base's yaw joint '{name}' is revolute in the URDF: a base turns "
                       "without end, and a motion turning through +-pi leaves its limits "
                       "(tasp inspect fails it); declare it continuous")
    for gname, group in robot.groups.items():
        gp = ("robot", "groups", gname)
        for i, name in enumerate(group.joints):
            joint((*gp, "joints", i), name, f"group '{gname}'")
        if group.tip and info and group.tip not in info.links:
            r.unknown((*gp, "tip"), "URDF link", group.tip, info.links)
        if group.gripper:
            for i, name in enumerate(group.gripper.joints):
                joint((*gp, "gripper", "joints", i), name, f"the gripper of group '{gname}'")
            for key in ("open", "closed"):
                check_limits(r, (*gp, "gripper", key), group.gripper.joints,
                             getattr(group.gripper, key), info,
                             context=f" (gripper '{key}' of group '{gname}')")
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
                r.error(cp, "bad-length", f"configuration '{cname}' gives "
                        f"{plural(len(values), 'value')} for group '{gname}', which has "
                        f"{plural(len(group.joints), 'joint')}")
                continue
            check_limits(r, cp, group.joints, values, info)
    if info:
        for i, pair in enumerate(robot.allowed_contacts):
            for k, link in enumerate(pair):
                if link not in info.links:
                    r.unknown(("robot", "allowed_contacts", i, k), "URDF link", link, info.links)
        movable = info.movable_joints()
        for joint in robot.accelerations:
            if joint not in movable:
                r.unknown(("robot", "accelerations", joint), "movable URDF joint", joint,
                          movable, key=True)
    return info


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
