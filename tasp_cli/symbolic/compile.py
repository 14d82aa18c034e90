"""Compile a validated (manifest, problem) pair into the task-level model of ``ir.py``.

What becomes what (docs/task-level.md has the full encoding):
- manifest types -> types with their hierarchy; predicates -> predicates; world objects
  with a ``type``, places and typed arm groups -> objects;
- each static model name ``s`` of an articulated object -> a predicate ``state_s(?o)``;
  an envelope change ``{model: ?d, from: a, to: b}`` -> precondition ``state_a(?d)``,
  effects ``not state_a(?d)``, ``state_b(?d)``;
- the navigation skill (``navigate: {to, at}``) gets a hidden trailing ``?from`` and a
  static link between the two places; a passage that needs a door in a state gets its own
  copy of the schema (``goto_via_d1_open``) whose precondition is that state, so the
  encoding stays free of disjunctions and quantifiers;
- placement symbols (entity abstraction) only where they matter: see ``_Builder.placements``.

Why skills keep their declared parameters first: plans are printed in the user's terms
(``Erase(b1, e1, p_b1)``); hidden parameters come after and are dropped from the text.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from tasp_cli.errors import UserError
from tasp_cli.manifest.check import known_types
from tasp_cli.manifest.check_problem import task_objects
from tasp_cli.manifest.literals import Lit
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.manifest.model import AttachChange, Change, DetachChange, ModelChange, Skill
from tasp_cli.manifest.names import is_subtype
from tasp_cli.symbolic import abstraction
from tasp_cli.symbolic.initial import initial_facts, state_predicates
from tasp_cli.symbolic.ir import ROOT, Action, Atom, Task
from tasp_cli.symbolic.kinematic import KinematicSymbols
from tasp_cli.symbolic.kinematic import lca as _lca
from tasp_cli.symbolic.kinematic import ref_type as _ref_type
from tasp_cli.symbolic.naming import ActionParams, Namer, PoseSymbols


@dataclass(frozen=True)
class Vocabulary:
    """The names the compiler chose, so that facts and states can be spoken about later.

    ``state_predicates`` maps a static model name to its predicate; ``models`` each
    articulated task object to its model names; ``at_pose`` is the pose predicate and
    ``symbols`` maps each placement symbol to the object or surface it belongs to (both
    empty when no placement symbols were created). ``initial`` names each movable
    object's initial pose (``e1_pose0``) whenever the task can speak of it: as a
    placement symbol, or, without placement symbols, through ``unmoved``, a predicate
    true of an object until a skill first takes it (see ``compile_problem``)."""

    state_predicates: Mapping[str, str] = field(default_factory=dict)
    models: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    at_pose: str | None = None
    symbols: Mapping[str, str] = field(default_factory=dict)
    names: frozenset[str] = frozenset()
    initial: Mapping[str, str] = field(default_factory=dict)
    unmoved: str | None = None
    #: each manifest predicate's kind, and for a derived one the problem's ``derive:``
    #: leaves out, the facts it would give: what explains an unreachable goal
    kinds: Mapping[str, str] = field(default_factory=dict)
    underived: Mapping[str, frozenset[Atom]] = field(default_factory=dict)
    #: ``attached(?o, ?group)`` (or ``attached(?o)`` when no attach names a task-level
    #: group): what each hand holds, maintained by the attach and detach changes
    attached: str | None = None
    #: ``rests_on(?o, ?surface)``: the surface a movable object stands on, set by every
    #: detach ``onto`` and cleared by every attach (refinement only, see compile_problem)
    rests_on: str | None = None
    #: the navigation skill's place predicate (``robot_at``), when there is one
    place_at: str | None = None
    #: ``held_with(?o, ?family)``: the grasp family each held object was taken with,
    #: when some grasp pose names a ``family``; ``grasp_poses`` maps (skill, family
    #: symbol) to the indices of that skill's grasp poses in the family
    held_with: str | None = None
    grasp_poses: Mapping[tuple[str, str], tuple[int, ...]] = field(default_factory=dict)

    @property
    def kinematic(self) -> frozenset[str]:
        """Predicates that describe the geometric state (the kinematic projection): what
        a failure fact may be conditioned on."""
        names = {self.attached, self.rests_on, self.place_at, self.unmoved, self.at_pose,
                 self.held_with, *self.state_predicates.values()}
        return frozenset(n for n in names if n)


@dataclass(frozen=True)
class Compiled:
    task: Task
    vocab: Vocabulary


def compile_problem(lp: LoadedProblem, *, placements: bool | None = None,
                    initial_poses: bool = False) -> Compiled:
    """Build the task. ``placements`` forces placement symbols on or off (default: only
    where a skill puts objects onto a surface with more than one slot).

    ``initial_poses`` makes each movable object's initial pose speakable when there are
    no placement symbols (which speak of it already): a predicate ``unmoved(?o)``, true
    at the start for every object a skill can take and deleted by each skill that takes
    it. Refinement asks for it so that an obstruction fact can be conditioned on an
    obstructer that has been in the way from the start ("while c1 is at c1_pose0, Pick
    (t) is blocked"): moving the object makes the condition false for good, the cheap
    half of what placement symbols say, without a symbol per slot."""
    m, p = lp.manifest.model, lp.model
    types = {t: (None if parent in (None, ROOT) else parent)
             for t, parent in known_types(m).items() if t != ROOT}
    objects = dict(sorted(task_objects(lp).items()))
    specs = {name: m.predicate(name) for name in m.predicates}
    predicates: dict[str, tuple[str, ...]] = {
        name: tuple(spec.args) for name, spec in specs.items() if spec is not None}
    namer = Namer([*types, *predicates, *(s.lower() for s in m.skills), *objects,
                    *p.rooms, ROOT])
    init = initial_facts(lp, specs, objects)
    underived = _underived(lp, specs, objects)

    models, state_preds = state_predicates(lp, types, objects, predicates, namer, init)

    builder = _Builder(lp, types, objects, predicates, namer, state_preds, init)
    at_pose, symbols = builder.placements(placements)
    initial = {o: s for s, o in symbols.items() if s in builder.initial}
    unmoved = None
    if at_pose is None and initial_poses:
        unmoved, initial = builder.unmoved_poses()
    attached = rests = None
    if initial_poses:
        attached = builder.attachments()
        rests = builder.supports() if at_pose is None else None
    held_with = builder.grasp_families()
    actions: list[Action] = []
    for sname, skill in m.skills.items():
        actions.extend(builder.skill_actions(sname, skill))
    task = Task(
        name=p.name,
        types=types,
        predicates=predicates,
        objects=objects,
        actions=tuple(actions),
        init=frozenset(init),
        goal=tuple(p.goal),
        skill_params={s: tuple(sk.params) for s, sk in m.skills.items()},
    )
    vocab = Vocabulary(state_predicates=state_preds, models=models,
                       at_pose=at_pose, symbols=symbols,
                       names=frozenset(namer.taken), initial=initial, unmoved=unmoved,
                       kinds={n: s.kind for n, s in specs.items() if s}, underived=underived,
                       attached=attached, rests_on=rests, held_with=held_with,
                       grasp_poses=dict(builder.grasp_poses),
                       place_at=next((sk.navigate.at for sk in m.skills.values()
                                      if sk.navigate), None))
    return Compiled(task, vocab)


def _underived(lp: LoadedProblem, specs: Mapping[str, Any],
               objects: dict[str, str]) -> dict[str, frozenset[Atom]]:
    """What each derived predicate the problem does not ask to derive would hold in the
    initial geometry: kept aside so that a failure can say a missing ``derive:`` was
    the cause."""
    m, p = lp.manifest.model, lp.model
    return {name: frozenset(abstraction.derive_facts(p, {name: spec}, [name], objects,
                                                     known_types(m)))
            for name, spec in specs.items()
            if spec and spec.kind == "derived" and name not in p.derive}


class _Builder(KinematicSymbols):
    """Per-skill translation; holds the shared tables the skills add to."""

    def __init__(self, lp: LoadedProblem, types: dict[str, str | None],
                 objects: dict[str, str], predicates: dict[str, tuple[str, ...]],
                 namer: Namer, state_preds: dict[str, str], init: set[Atom]) -> None:
        self.lp, self.types, self.objects = lp, types, objects
        self.predicates, self.namer, self.state_preds, self.init = (
            predicates, namer, state_preds, init)
        self.pose: PoseSymbols | None = None  # placement predicates and type, when enabled
        self.initial: dict[str, str] = {}  # initial pose symbol -> its movable object
        self.unmoved: str | None = None    # the initial-pose predicate, when enabled
        #: the attachment predicate and the task-level groups it names (empty: unary)
        self.attached: str | None = None
        self.hands: list[str] = []
        #: the support predicate and the surfaces it names
        self.rests: str | None = None
        self.supports_of: list[str] = []
        #: grasp families: the held_with predicate, the family type, each skill's
        #: family symbols (family name -> symbol) and (skill, symbol) -> pose indices
        self.held_with: str | None = None
        self.family_type = ""
        self.families: dict[str, dict[str, str]] = {}
        self.family_pre: dict[str, str] = {}
        self.grasp_poses: dict[tuple[str, str], tuple[int, ...]] = {}

    def _is(self, t: str, sup: str) -> bool:
        return is_subtype({**self.types, ROOT: None}, t, sup)

    # ------------------------------------------------------------ skills

    def skill_actions(self, sname: str, skill: Skill) -> list[Action]:
        ps = ActionParams(skill.params)
        pre, eff = list(skill.pre), list(skill.effects)
        for ch in (skill.envelope.changes if skill.envelope else []):
            self._change_literals(sname, skill, ch, ps, pre, eff)
        if skill.navigate is None:
            return [Action(sname.lower(), sname, tuple(ps.params), ps.declared, tuple(pre),
                           tuple(eff), skill.cost)]
        return self._navigate_actions(sname, skill, ps, pre, eff)

    def _change_literals(self, sname: str, skill: Skill, ch: Change, ps: ActionParams,
                         pre: list[Lit], eff: list[Lit]) -> None:
        """What one envelope change adds to the skill's preconditions and effects: the
        model state it leaves and enters, the kinematic facts, the grasp family, and
        the initial pose or placement slot it takes or fills."""
        if isinstance(ch, ModelChange):
            a, b = self.state_preds[ch.from_], self.state_preds[ch.to]
            pre.append(Lit(predicate=a, args=(ch.model,)))
            if a != b:
                eff += [Lit(predicate=a, args=(ch.model,), negated=True),
                        Lit(predicate=b, args=(ch.model,))]
        if isinstance(ch, (AttachChange, DetachChange)):
            eff += self._kinematic_effects(skill, ch)
        if isinstance(ch, AttachChange) and sname in self.families:
            g = ps.hidden("grasp", self.family_type)
            pre.append(Lit(predicate=self.family_pre[sname], args=(g,)))
            eff.append(Lit(predicate=self.held_with or "", args=(ch.attach, g)))
        elif isinstance(ch, DetachChange) and self.held_with:
            eff += [Lit(predicate=self.held_with, args=(ch.detach, sym), negated=True)
                    for sym in sorted({v for f in self.families.values()
                                       for v in f.values()})]
        if isinstance(ch, AttachChange) and self.unmoved:
            eff.append(Lit(predicate=self.unmoved, args=(ch.attach,), negated=True))
        elif isinstance(ch, AttachChange) and self.pose:
            at, free = self.pose.at_pose, self.pose.slot_free
            v = ps.hidden("pose", self.pose.type)
            pre.append(Lit(predicate=at, args=(ch.attach, v)))
            eff += [Lit(predicate=at, args=(ch.attach, v), negated=True),
                    Lit(predicate=free, args=(v,))]
        elif isinstance(ch, DetachChange) and ch.onto and self.pose:
            at, free, on = self.pose.at_pose, self.pose.slot_free, self.pose.slot_on
            v = ps.hidden("slot", self.pose.type)
            pre += [Lit(predicate=on, args=(v, ch.onto)), Lit(predicate=free, args=(v,))]
            eff += [Lit(predicate=at, args=(ch.detach, v)),
                    Lit(predicate=free, args=(v,), negated=True)]

    def _navigate_actions(self, sname: str, skill: Skill, ps: ActionParams,
                          pre: list[Lit], eff: list[Lit]) -> list[Action]:
        """The navigation skill's actions: from a hidden ``?from`` to its place, one copy
        per static link (a door gate adds the door's state to the precondition)."""
        nav = skill.navigate
        assert nav is not None
        base = sname.lower()
        if len(self.predicates.get(nav.at, ())) != 1:
            raise UserError(f"skill '{sname}': navigate.at '{nav.at}' must be a predicate "
                            "with one argument (the place)")
        origin = ps.hidden("from", _ref_type(skill, nav.to, self.objects))
        pre.append(Lit(predicate=nav.at, args=(origin,)))
        eff += [Lit(predicate=nav.at, args=(origin,), negated=True),
                Lit(predicate=nav.at, args=(nav.to,))]
        out = []
        for link, gate in self._navigation(sname, skill):
            extra = [Lit(predicate=link, args=(origin, nav.to))]
            name = base
            if gate is not None:
                door, state = gate
                extra.append(Lit(predicate=self.state_preds[state], args=(door,)))
                name = self.namer.fresh(f"{base}_via_{door}_{state}")
            out.append(Action(name, sname, tuple(ps.params), ps.declared, tuple(pre + extra),
                              tuple(eff), skill.cost))
        return out

    # -------------------------------------------------------- navigation

    def _navigation(self, sname: str, skill: Skill) -> list[tuple[str, tuple[str, str] | None]]:
        """Static link predicates: one for places joined freely, one per door gate."""
        p = self.lp.model
        rooms = abstraction.place_rooms(p)
        if p.rooms:
            lost = [pl for pl, r in rooms.items() if r is None]
            if lost:
                raise UserError(f"place '{lost[0]}' names no room and its base lies in none of "
                                f"the rooms ({', '.join(sorted(p.rooms))})")
        parent = {r: r for r in p.rooms}

        def zone(r: str | None) -> str:
            if r is None:
                return ""
            while parent[r] != r:
                r = parent[r]
            return r

        for ps in p.passages:
            if ps.door is None:
                a, b = sorted((zone(ps.between[0]), zone(ps.between[1])))
                parent[b] = a
        place_type = _ref_type(skill, skill.navigate.to, self.objects) if skill.navigate \
            else ROOT
        places = sorted(pl for pl in p.places if self._is(self.objects.get(pl, ROOT),
                                                          place_type))
        zones = {pl: zone(rooms[pl]) for pl in places}
        link = self.namer.fresh("link")
        self.predicates[link] = (place_type, place_type)
        for a in places:
            for b in places:
                if a != b and zones[a] == zones[b]:
                    self.init.add((link, a, b))
        out: list[tuple[str, tuple[str, str] | None]] = [(link, None)]
        gates: dict[tuple[str, str], str] = {}
        for ps in p.passages:
            if ps.door is None or ps.when is None or ps.door not in self.objects:
                continue
            za, zb = zone(ps.between[0]), zone(ps.between[1])
            if za == zb:
                continue
            key = (ps.door, ps.when)
            if key not in gates:
                gates[key] = self.namer.fresh(f"link_via_{ps.door}_{ps.when}")
                self.predicates[gates[key]] = (place_type, place_type)
                out.append((gates[key], key))
            for a in places:
                for b in places:
                    if {zones[a], zones[b]} == {za, zb}:
                        self.init.add((gates[key], a, b))
        return out

    # -------------------------------------------------------- placements

    def _attach_types(self) -> list[str]:
        return [_ref_type(skill, ch.attach, self.objects)
                for skill in self.lp.manifest.model.skills.values()
                for ch in (skill.envelope.changes if skill.envelope else [])
                if isinstance(ch, AttachChange)]

    def _takeable(self, attach_types: list[str]) -> list[str]:
        """Movable task objects some attach skill can take, not held at the start."""
        p = self.lp.model
        return [o for o, obj in sorted(p.objects.items()) if obj.movable and o in
                self.objects and o not in p.robot.holding and
                any(self._is(self.objects[o], t) for t in attach_types)]

    def unmoved_poses(self) -> tuple[str | None, dict[str, str]]:
        """The ``unmoved`` predicate and each takeable object's initial pose name (a name
        for facts, not a PDDL object: without placement symbols there is no pose type)."""
        attach_types = self._attach_types()
        movables = self._takeable(attach_types)
        if not movables:
            return None, {}
        self.unmoved = self.namer.fresh("unmoved")
        self.predicates[self.unmoved] = (_lca(self.types, attach_types),)
        out = {}
        for o in movables:
            out[o] = self.namer.fresh(f"{o}_pose0")
            self.init.add((self.unmoved, o))
        return self.unmoved, out

    def placements(self, force: bool | None) -> tuple[str | None, dict[str, str]]:
        """Entity abstraction for placements: a symbol per surface slot and per movable
        object's initial pose, with hidden pose/slot parameters on the skills that attach
        and detach. Created only when asked, or when some skill detaches onto a surface
        with ``slots > 1``: with one slot a placement symbol says nothing ``on`` does not,
        and every symbol multiplies the groundings."""
        m, p = self.lp.manifest.model, self.lp.model
        surfaces = {o: obj.surface for o, obj in sorted(p.objects.items())
                    if obj.surface is not None and o in self.objects}
        attach_types, onto_types = [], []
        for skill in m.skills.values():
            for ch in (skill.envelope.changes if skill.envelope else []):
                if isinstance(ch, AttachChange):
                    attach_types.append(_ref_type(skill, ch.attach, self.objects))
                elif isinstance(ch, DetachChange) and ch.onto:
                    onto_types.append(_ref_type(skill, ch.onto, self.objects))
        targets = [o for o in surfaces if any(self._is(self.objects[o], t) for t in onto_types)]
        enabled = force if force is not None else any(
            surfaces[o].slots > 1 for o in targets)
        if not enabled or not attach_types:
            return None, {}
        ptype = self.namer.fresh("placement")
        self.types[ptype] = None
        initial = {self.namer.fresh(f"{o}_pose0"): o for o in self._takeable(attach_types)}
        self.initial = dict(initial)
        slots = {self.namer.fresh(f"{o}_slot{i}"): o
                 for o in targets for i in range(1, surfaces[o].slots + 1)}
        pose = self.pose = PoseSymbols(type=ptype, at_pose=self.namer.fresh("at_pose"),
                                       slot_free=self.namer.fresh("slot_free"),
                                       slot_on=self.namer.fresh("slot_on"))
        self.predicates[pose.at_pose] = (_lca(self.types, attach_types), ptype)
        self.predicates[pose.slot_free] = (ptype,)
        self.predicates[pose.slot_on] = (ptype, _lca(self.types, onto_types))
        for sym, owner in initial.items():
            self.objects[sym] = ptype
            self.init.add((pose.at_pose, owner, sym))
        for sym, owner in slots.items():
            self.objects[sym] = ptype
            self.init |= {(pose.slot_free, sym), (pose.slot_on, sym, owner)}
        return pose.at_pose, {**initial, **slots}
