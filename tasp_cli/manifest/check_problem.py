"""Cross-reference checks of a problem against its manifest.

Object types, poses ``relative_to`` other objects (no cycles), static models and
their states, mesh and URDF files, rooms, places and passages, the robot's start,
initial facts and goals (predicates, arity, object types), and the object names
that the manifest's envelopes refer to. What a skill needs of the objects it may
be applied to (frames, parts, static models) is in ``check_frames``; geometric
sanity (surfaces, places inside rooms) in ``check_world``.
"""

from __future__ import annotations

from typing import Any

from tasp_cli.errors import Diagnostic
from tasp_cli.manifest.check import known_types, literal_spec, robot_urdf
from tasp_cli.manifest.check_frames import check_pose_frames, check_skill_needs
from tasp_cli.manifest.check_world import check_geometry
from tasp_cli.manifest.common import MeshShape, is_param, param_name
from tasp_cli.manifest.literals import Lit
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.manifest.meshcheck import MeshError, inspect_mesh
from tasp_cli.manifest.messages import declared, plural
from tasp_cli.manifest.model import PlanarBase
from tasp_cli.manifest.names import RESERVED, is_subtype
from tasp_cli.manifest.report import Reporter, check_limits, file_problem, literal_offset
from tasp_cli.manifest.urdf import UrdfError, read_urdf


def task_objects(lp: LoadedProblem) -> dict[str, str]:
    """Every task-level object and its type: typed world objects, places, typed groups."""
    m, p = lp.manifest.model, lp.model
    out: dict[str, str] = {n: o.type for n, o in p.objects.items() if o.type}
    place_type = place_type_of(lp)
    if place_type:
        out.update({n: place_type for n in p.places})
    out.update({g: grp.type for g, grp in m.robot.groups.items() if grp.type})
    return out


def place_type_of(lp: LoadedProblem) -> str | None:
    """Places take the type of the navigation skill's destination parameter."""
    for skill in lp.manifest.model.skills.values():
        if skill.navigate and is_param(skill.navigate.to):
            return skill.params.get(param_name(skill.navigate.to))
    return None


def check_problem(lp: LoadedProblem) -> list[Diagnostic]:
    r = Reporter(lp.doc)
    m, p = lp.manifest.model, lp.model
    types = known_types(m)
    _namespace(r, lp)
    for name, obj in p.objects.items():
        _object(r, lp, types, name, obj)
    _cycles(r, lp)
    check_pose_frames(r, lp)
    _navigation(r, lp)
    _robot_start(r, lp)
    objs = task_objects(lp)
    for key in ("init", "goal"):
        _facts(r, lp, types, objs, key, getattr(p, key))
    for i, name in enumerate(p.derive):
        spec = m.predicate(name)
        if spec is None:
            r.unknown(("derive", i), "predicate", name, m.predicates)
        elif spec.kind != "derived":
            r.error(("derive", i), "bad-value", f"predicate '{name}' is {spec.kind}, not derived "
                    "from geometry (give it kind: derived and a relation)")
    for i, pair in enumerate(p.allowed_contacts):
        for k, name in enumerate(pair):
            if name not in p.objects:
                r.unknown(("allowed_contacts", i, k), "object", name, p.objects)
    if p.goal_configuration:
        _configuration(r, lp, ("goal_configuration",), p.goal_configuration)
    if not p.goal and not p.goal_configuration:
        r.error(("goal",), "no-goal", "the problem has no goal: give 'goal' facts or a "
                "'goal_configuration'", key=True)
    _manifest_refs(r, lp)
    check_skill_needs(r, lp)
    check_geometry(r, lp)
    return r.items


def _object(r: Reporter, lp: LoadedProblem, types: dict[str, str | None], name: str,
            obj: Any) -> None:
    objects = lp.model.objects
    op = ("objects", name)
    if obj.type and obj.type not in types:
        r.unknown((*op, "type"), "type", obj.type, types)
    rel = obj.pose.relative_to
    if rel != "world" and rel not in objects:
        r.unknown((*op, "pose", "relative_to"), "object", rel, objects)
    shapes: list[tuple[tuple[Any, ...], Any]] = []
    if obj.shape is not None:
        shapes.append(((*op, "shape"), obj.shape))
    shapes += [((*op, "shapes", i), s) for i, s in enumerate(obj.shapes or [])]
    for mname, model in (obj.models or {}).items():
        shapes += [((*op, "models", mname, "shapes", i), s) for i, s in enumerate(model.shapes)]
    for pname, part in obj.parts.items():
        shapes += [((*op, "parts", pname, "shapes", i), s) for i, s in enumerate(part.shapes)]
    for sp, s in shapes:
        if isinstance(s, MeshShape):
            _mesh(r, lp, sp, s.mesh)
    if obj.models is not None and obj.state not in obj.models:
        r.unknown((*op, "state"), "static model", str(obj.state), obj.models)
    if obj.sim_model:
        _sim_model(r, lp, op, obj)


def _namespace(r: Reporter, lp: LoadedProblem) -> None:
    m, p = lp.manifest.model, lp.model
    taken: dict[str, str] = {t: "type" for t in m.types}
    taken.update({q: "predicate" for q in m.predicates})
    taken.update({s.lower(): "skill" for s in m.skills})
    taken.update({g: "joint group" for g, grp in m.robot.groups.items() if grp.type})
    for section in ("objects", "places", "rooms"):
        for name in getattr(p, section):
            if name in RESERVED:
                r.error((section, name), "reserved-name", f"'{name}' is a reserved word in "
                        "PDDL; choose another name", key=True)
            elif name in taken:
                r.error((section, name), "name-clash", f"'{name}' clashes with the "
                        f"{taken[name]} of the same name: types, predicates, skills and objects "
                        "share one lowercase PDDL namespace", key=True)
            taken.setdefault(name, section[:-1])
    for name in p.places:
        if name in p.objects:
            r.error(("places", name), "name-clash", f"place '{name}' has the name of an object",
                    key=True)
    for name in p.rooms:
        if name in p.objects or name in p.places:
            r.error(("rooms", name), "name-clash", f"room '{name}' has the name of an object or "
                    "place", key=True)


def _mesh(r: Reporter, lp: LoadedProblem, sp: tuple[Any, ...], mesh: str) -> None:
    """A mesh is checked as a URDF is: it must be a regular file whose header (and
    declared counts) make sense, found without loading it (manifest/meshcheck.py)."""
    bad = file_problem("mesh file", mesh, lp.base_dir)
    if bad is not None:
        r.error((*sp, "mesh"), *bad)
        return
    try:
        inspect_mesh(lp.base_dir / mesh)
    except MeshError as exc:
        r.error((*sp, "mesh"), "bad-mesh", f"mesh file '{mesh}': {exc}")
    except OSError as exc:
        r.error((*sp, "mesh"), "unreadable", f"mesh file '{mesh}': {exc.strerror}")


def _sim_model(r: Reporter, lp: LoadedProblem, op: tuple[Any, ...], obj: Any) -> None:
    sm = obj.sim_model
    path = lp.resolve(sm.urdf)
    joint = None
    bad = file_problem("URDF file", sm.urdf, lp.base_dir)
    if bad is not None:
        r.error((*op, "sim_model", "urdf"), *bad)
    else:
        try:
            info = read_urdf(path)
            joint = info.joints.get(sm.joint)
            if joint is None:
                r.unknown((*op, "sim_model", "joint"), "URDF joint", sm.joint,
                          info.movable_joints())
        except UrdfError as exc:
            r.error((*op, "sim_model", "urdf"), "bad-urdf", f"{sm.urdf}: {exc}")
    for state, value in sm.states.items():
        if state not in (obj.models or {}):
            r.unknown((*op, "sim_model", "states", state), "static model", state,
                      obj.models or {}, key=True)
        elif joint is not None and not (joint.lower - 1e-6 <= value <= joint.upper + 1e-6):
            r.error((*op, "sim_model", "states", state), "out-of-limits",
                    f"{value:g} is outside the limits of joint '{sm.joint}' "
                    f"[{joint.lower:g}, {joint.upper:g}]")
    missing = [s for s in (obj.models or {}) if s not in sm.states]
    if missing:
        r.error((*op, "sim_model", "states"), "missing-state", "sim_model gives no joint value "
                f"for static model(s) {', '.join(missing)}: every static model must agree with "
                "the articulated model")


def _cycles(r: Reporter, lp: LoadedProblem) -> None:
    objects = lp.model.objects
    reported: set[str] = set()
    for start in objects:
        chain = [start]
        cur = start
        while True:
            rel = objects[cur].pose.relative_to
            if rel == "world" or rel not in objects:
                break
            if rel in chain:
                cycle = [*chain[chain.index(rel):], rel]
                if not reported.intersection(cycle):
                    r.error(("objects", rel, "pose", "relative_to"), "relative-cycle",
                            "poses are relative to each other in a cycle: " + " -> ".join(cycle))
                reported.update(cycle)
                break
            chain.append(rel)
            cur = rel


def _navigation(r: Reporter, lp: LoadedProblem) -> None:
    m, p = lp.manifest.model, lp.model
    if p.places and place_type_of(lp) is None:
        r.error(("places",), "no-navigation", "the problem has places but the manifest has no "
                "navigation skill (a skill with 'navigate')", key=True)
    for name, place in p.places.items():
        pp = ("places", name)
        if place.room and place.room not in p.rooms:
            r.unknown((*pp, "room"), "room", place.room, p.rooms)
        if place.room is None and place.base is None:
            r.error(pp, "bad-place", f"place '{name}' needs a 'room' or a 'base' pose to derive "
                    "its room from", key=True)
        for i, obj in enumerate(place.near):
            if obj not in p.objects:
                r.unknown((*pp, "near", i), "object", obj, p.objects)
    for i, passage in enumerate(p.passages):
        pp = ("passages", i)
        for k, room in enumerate(passage.between):
            if room not in p.rooms:
                r.unknown((*pp, "between", k), "room", room, p.rooms)
        if passage.between[0] == passage.between[1]:
            r.error((*pp, "between", 1), "bad-value", f"a passage joins two different rooms, "
                    f"not '{passage.between[0]}' to itself")
        if passage.door:
            door = p.objects.get(passage.door)
            if door is None:
                r.unknown((*pp, "door"), "object", passage.door, p.objects)
            elif not door.models:
                r.error((*pp, "door"), "not-articulated", f"'{passage.door}' has no static models "
                        "(closed/open), so it cannot gate a passage")
            elif passage.when not in door.models:
                r.unknown((*pp, "when"), "static model", str(passage.when), door.models,
                          suffix=f" of '{passage.door}'")
    planar = isinstance(m.robot.base, PlanarBase)
    if (p.rooms or p.places) and not planar:
        r.error(("places",) if p.places else ("rooms",), "fixed-base",
                "rooms and places need a robot with a planar base", key=True)


def _configuration(r: Reporter, lp: LoadedProblem, path: tuple[Any, ...], conf: Any) -> None:
    robot = lp.manifest.model.robot
    if isinstance(conf, str):
        if conf not in robot.configurations:
            r.unknown(path, "configuration", conf, robot.configurations)
        return
    urdf = robot_urdf(lp.manifest)
    for g, v in conf.items():
        if g not in robot.groups:
            r.unknown((*path, g), "joint group", g, robot.groups, key=True)
        elif isinstance(v, str):
            named = robot.configurations.get(v)
            if named is None:
                r.unknown((*path, g), "configuration", v, robot.configurations)
            elif g not in named:
                r.error((*path, g), "bad-value", f"configuration '{v}' has no values for "
                        f"group '{g}'")
        elif len(v) != len(robot.groups[g].joints):
            r.error((*path, g), "bad-length", f"group '{g}' has "
                    f"{plural(len(robot.groups[g].joints), 'joint')}, got "
                    f"{plural(len(v), 'value')}")
        else:
            check_limits(r, (*path, g), robot.groups[g].joints, v, urdf)


def _robot_start(r: Reporter, lp: LoadedProblem) -> None:
    m, p = lp.manifest.model, lp.model
    start = p.robot
    planar = isinstance(m.robot.base, PlanarBase)
    if planar and start.base is None:
        r.error(("robot",), "missing-key", "a robot with a planar base needs its start "
                "'base: [x, y, yaw]'", key=True)
    if not planar and start.base is not None:
        r.error(("robot", "base"), "fixed-base", "this robot's base is fixed: give 'pose', not "
                "'base'")
    if start.configuration is not None:
        _configuration(r, lp, ("robot", "configuration"), start.configuration)
    if start.place and start.place not in p.places:
        r.unknown(("robot", "place"), "place", start.place, p.places)
    hands: dict[str, str] = {}
    for obj, held in start.holding.items():
        hp = ("robot", "holding", obj)
        if obj not in p.objects:
            r.unknown(hp, "object", obj, p.objects, key=True)
        elif not p.objects[obj].movable:
            r.error(hp, "not-movable", f"'{obj}' is held at the start but not movable (add "
                    "'movable: true' to it)", key=True)
        if held.group not in m.robot.groups:
            r.unknown((*hp, "group"), "joint group", held.group, m.robot.groups)
        elif held.group in hands:
            r.error((*hp, "group"), "bad-value", f"group '{held.group}' already holds "
                    f"'{hands[held.group]}': one object per hand")
        hands.setdefault(held.group, obj)
    _start_place_facts(r, lp)


def _start_place_facts(r: Reporter, lp: LoadedProblem) -> None:
    """The robot's start place and the initial 'at' facts of the navigation skill agree."""
    nav = next((s.navigate for s in lp.manifest.model.skills.values() if s.navigate), None)
    p = lp.model
    if nav is None:
        return
    facts = [(i, lit) for i, lit in enumerate(p.init) if lit.predicate == nav.at
             and len(lit.args) == 1]
    for i, _ in facts[1:]:
        r.error(("init", i), "bad-value", f"the robot is at one place at the start, but "
                f"'{nav.at}' holds for {', '.join(repr(x.args[0]) for _, x in facts)}")
    start = p.robot.place
    for i, lit in facts:
        if start in p.places and lit.args[0] != start and lit.args[0] in p.places:
            r.error(("init", i), "bad-value", f"'{lit}' contradicts the robot's start place "
                    f"'{start}' (robot.place, line {r.line_of(('robot', 'place'))})",
                    offset=literal_offset(r.doc, ("init", i), lit, 0))


def _facts(r: Reporter, lp: LoadedProblem, types: dict[str, str | None], objs: dict[str, str],
           key: str, lits: list[Lit]) -> None:
    m = lp.manifest.model
    for i, lit in enumerate(lits):
        path = (key, i)
        spec = literal_spec(r, m, path, lit)
        if spec is None:
            continue
        if key == "init" and lit.negated:
            r.error(path, "negated-init", "initial facts are positive: whatever is not listed "
                    "is false (closed world)")
        for k, (arg, want) in enumerate(zip(lit.args, spec.args, strict=True)):
            off = literal_offset(r.doc, path, lit, k)
            if is_param(arg):
                r.error(path, "variable-in-problem", f"'{arg}' is a parameter; problems name "
                        "objects", offset=off)
                continue
            if arg not in objs:
                extra = "" if arg not in lp.model.objects else " (it has no 'type', so it is " \
                    "plain geometry, not a task-level object)"
                r.error(path, "unknown-name", f"unknown object '{arg}'{extra}"
                        f"{'' if extra else declared(arg, objs)}", offset=off)
                continue
            have = objs[arg]
            if want in types and have in types and not is_subtype(types, have, want):
                r.error(path, "type-mismatch", f"'{lit.predicate}' expects a {want} as argument "
                        f"{k + 1}, but '{arg}' is a {have}", offset=off)


def _manifest_refs(r: Reporter, lp: LoadedProblem) -> None:
    """Object names (not $params) used in the manifest's envelopes must exist here."""
    objects = lp.model.objects
    reported: set[str] = set()
    for sname, skill in lp.manifest.model.skills.items():
        env = skill.envelope
        if env is None:
            continue
        refs: list[str] = []

        def collect(node: Any, refs: list[str] = refs) -> None:
            if isinstance(node, dict):
                for k, v in node.items():
                    if k in ("relative_to", "face", "model", "attach", "detach", "onto", "of",
                             "object") and isinstance(v, str):
                        refs.append(v)
                    else:
                        collect(v)
            elif isinstance(node, list):
                for v in node:
                    collect(v)

        collect(env.model_dump())
        for ref in refs:
            if is_param(ref) or ref in ("world", "initiation") or ref in objects:
                continue
            if ref in reported:
                continue
            reported.add(ref)
            r.error(("manifest",), "unknown-name", f"skill '{sname}' in the manifest refers to "
                    f"object '{ref}', which this problem does not define"
                    f"{declared(ref, objects)}")
