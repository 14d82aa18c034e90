"""Obstruction facts: "while object o is in discrete state s, grounded skill g is blocked".

Semantics (docs/refinement.md): a fact is conditional and never deleted. When ``o`` leaves
``s`` the condition is false and ``g`` is free again; when ``o`` returns to ``s``, ``g`` is
blocked again. Deleting facts on a state change would make the planner forget and loop.

Encoding, quantifier-free so that A* with LM-cut (no axioms, no conditional effects) and
every other engine accept it. For each schema of the blocked skill, its possible
groundings are split by *which* facts apply to them:
- the original schema keeps the groundings no fact mentions, through a static guard
  ``(not (guarded_erase ?board ?eraser ?at))``;
- each distinct set of conditions gets a copy of the schema, ``erase_guarded_1``, limited
  to its groundings by a static ``(guarded_erase_1 ...)`` and carrying the negated
  conditions, e.g. ``(not (state_open d1))``, ``(not (at_pose c1 f1_slot2))`` or, for an
  object that has been in the way since the start and the task has no placement symbols,
  ``(not (unmoved c1))``.
The partition is exact even when facts overlap, and the copies have the original effects,
so a plan found with the copies means the same as one without (``ir.step_action``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

from tasp_cli.errors import UserError, did_you_mean
from tasp_cli.manifest.common import param_ref
from tasp_cli.manifest.literals import Lit
from tasp_cli.symbolic.compile import Vocabulary
from tasp_cli.symbolic.ir import Action, Atom, Task
from tasp_cli.symbolic.naming import Namer

FactKind = Literal["model", "pose", "support"]
WILDCARD = "*"


@dataclass(frozen=True)
class ObstructionFact:
    """While ``obstructer`` is in ``state`` (a static model name for kind ``model``, a
    placement symbol for kind ``pose``, the surface it rests on for kind ``support``),
    ``skill`` with leading declared arguments ``args``
    is blocked. Trailing arguments left out, and ``*``, match any value. ``provenance``
    records where the fact came from (plan, step, query, contacts); it does not take part
    in equality, so the same fact learned twice is kept once."""

    obstructer: str
    state: str
    kind: FactKind
    skill: str
    args: tuple[str, ...] = ()
    provenance: Mapping[str, Any] = field(default_factory=dict, compare=False, hash=False)

    def __str__(self) -> str:
        where = {"pose": f"at {self.state}", "support": f"on {self.state}"}.get(
            self.kind, self.state)
        return f"while {self.obstructer} is {where}, {self.skill}({', '.join(self.args)}) " \
               "is blocked"

    def clause(self, vocab: Vocabulary) -> tuple[Atom, ...]:
        """The atoms that may not all hold when the skill runs: its one condition."""
        return (condition(vocab, self),)

    def to_json(self) -> dict[str, Any]:
        return {"obstructer": self.obstructer, "state": self.state, "kind": self.kind,
                "skill": self.skill, "args": list(self.args),
                "provenance": dict(self.provenance)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ObstructionFact:
        return cls(obstructer=data["obstructer"], state=data["state"], kind=data["kind"],
                   skill=data["skill"], args=tuple(data.get("args", ())),
                   provenance=dict(data.get("provenance", {})))


def check_fact(task: Task, vocab: Vocabulary, fact: ObstructionFact) -> ObstructionFact:
    """Reject a fact that names something the task does not have; return it with the
    skill spelled as in the manifest."""
    skills = {s.lower(): s for s in task.skill_params}
    skill = skills.get(fact.skill.lower())
    if skill is None:
        raise UserError(f"obstruction fact: unknown skill '{fact.skill}'"
                        f"{did_you_mean(fact.skill, task.skill_params)}")
    if fact.obstructer not in task.objects:
        raise UserError(f"obstruction fact: unknown object '{fact.obstructer}'"
                        f"{did_you_mean(fact.obstructer, task.objects)}")
    if fact.kind == "model":
        models = vocab.models.get(fact.obstructer)
        if not models:
            raise UserError(f"obstruction fact: '{fact.obstructer}' has no static models")
        if fact.state not in models:
            raise UserError(f"obstruction fact: '{fact.obstructer}' has no static model "
                            f"'{fact.state}'{did_you_mean(fact.state, models)}")
    elif fact.kind == "pose":
        if vocab.unmoved is not None and vocab.at_pose is None:
            start = vocab.initial.get(fact.obstructer)
            if fact.state != start:
                raise UserError(f"obstruction fact: '{fact.state}' is not the initial pose "
                                f"of '{fact.obstructer}'"
                                + (f" (that is '{start}')" if start else
                                   " (no skill takes it)"))
        elif vocab.at_pose is None:
            raise UserError("obstruction fact of kind 'pose': this task has no placement "
                            "symbols (compile with placements enabled)")
        elif fact.state not in vocab.symbols:
            raise UserError(f"obstruction fact: unknown placement symbol '{fact.state}'"
                            f"{did_you_mean(fact.state, vocab.symbols)}")
    elif fact.kind == "support":
        if vocab.rests_on is None:
            raise UserError("obstruction fact of kind 'support': this task does not track "
                            "supports (compile with initial_poses and a skill that detaches "
                            "onto a surface)")
        if fact.state not in task.objects:
            raise UserError(f"obstruction fact: unknown surface '{fact.state}'"
                            f"{did_you_mean(fact.state, task.objects)}")
    else:
        raise UserError("obstruction fact: kind must be 'model', 'pose' or 'support', not "
                        f"'{fact.kind}'")
    declared = task.skill_params[skill]
    if len(fact.args) > len(declared):
        raise UserError(f"obstruction fact: {skill} takes {len(declared)} argument(s), "
                        f"got {len(fact.args)}")
    sample = task.actions_of(skill)[0]
    for arg, param in zip(fact.args, sample.params, strict=False):
        if arg == WILDCARD:
            continue
        if arg not in task.objects:
            raise UserError(f"obstruction fact: unknown object '{arg}'"
                            f"{did_you_mean(arg, task.objects)}")
        if not task.is_a(arg, param.type):
            raise UserError(f"obstruction fact: {skill} expects a {param.type} for "
                            f"'{param.name}', but '{arg}' is a {task.objects[arg]}")
    return replace(fact, skill=skill)


def condition(vocab: Vocabulary, fact: ObstructionFact) -> Atom:
    """The atom that is true exactly while the obstructer is in the fact's state."""
    if fact.kind == "support":
        assert vocab.rests_on is not None
        return (vocab.rests_on, fact.obstructer, fact.state)
    if fact.kind == "pose":
        if vocab.at_pose is None:
            assert vocab.unmoved is not None
            return (vocab.unmoved, fact.obstructer)
        return (vocab.at_pose, fact.obstructer, fact.state)
    return (vocab.state_predicates[fact.state], fact.obstructer)


def pose_symbol(vocab: Vocabulary, state: Iterable[Atom], obj: str) -> str | None:
    """The pose symbol ``obj`` is at in a symbolic state: a placement symbol, or its
    initial pose while it is unmoved; None when the task cannot name where it is (moved
    by a skill, no placement symbols): a fact about it could then say nothing true."""
    for atom in sorted(state):
        if vocab.at_pose is not None and atom[0] == vocab.at_pose and atom[1] == obj:
            return atom[2]
        if vocab.unmoved is not None and atom == (vocab.unmoved, obj):
            return vocab.initial.get(obj)
    return None


def support_of(vocab: Vocabulary, state: Iterable[Atom], obj: str) -> str | None:
    """The surface ``obj`` rests on in a symbolic state (None: held, or not tracked)."""
    if vocab.rests_on is None:
        return None
    for atom in sorted(state):
        if atom[0] == vocab.rests_on and atom[1] == obj:
            return atom[2]
    return None


def matches(fact: ObstructionFact, args: Sequence[str]) -> bool:
    return all(f in (WILDCARD, a) for f, a in zip(fact.args, args, strict=False))


def apply_facts(task: Task, vocab: Vocabulary, facts: Iterable[Any]) -> Task:
    """The task with every fact encoded (see the module docstring). A fact is anything
    with ``skill``, ``args`` and ``clause(vocab)``: the atoms that may not all hold when
    the skill runs (one atom for an obstruction fact, a failure fact's context)."""
    facts = list(facts)
    if not facts:
        return task
    namer = Namer([*vocab.names, *task.predicates, *(a.name for a in task.actions)])
    predicates = dict(task.predicates)
    init = set(task.init)
    guards = set(task.guards)
    actions: list[Action] = []
    statics = task.static_predicates()
    for action in task.actions:
        relevant = [(f, tuple(sorted(set(f.clause(vocab))))) for f in facts
                    if f.skill == action.skill]
        groups: dict[frozenset[tuple[Atom, ...]], list[tuple[str, ...]]] = {}
        if relevant:
            for args in task.possible_groundings(action, statics):
                clauses = frozenset(c for f, c in relevant if _matches(f, args))
                if clauses:
                    groups.setdefault(clauses, []).append(args)
        if not groups:
            actions.append(action)
            continue
        types = tuple(p.type for p in action.params)
        pargs = tuple(param_ref(p.name) for p in action.params)
        guarded = namer.fresh(f"guarded_{action.name}")
        predicates[guarded] = types
        guards.add(guarded)
        actions.append(replace(action, pre=(*action.pre,
                                            Lit(predicate=guarded, args=pargs, negated=True))))
        for k, clauses in enumerate(sorted(groups, key=sorted), start=1):
            for args in groups[clauses]:
                init.add((guarded, *args))
            choices = _choices(clauses)
            if not choices:
                continue                  # an unconditional fact: never applicable
            member = namer.fresh(f"guarded_{action.name}_{k}")
            predicates[member] = types
            guards.add(member)
            for args in groups[clauses]:
                init.add((member, *args))
            for conds in choices:
                extra = [Lit(predicate=member, args=pargs)]
                extra += [Lit(predicate=c[0], args=c[1:], negated=True) for c in conds]
                actions.append(replace(action, name=namer.fresh(f"{action.name}_guarded_{k}"),
                                       pre=(*action.pre, *extra)))
    return replace(task, predicates=predicates, init=frozenset(init), actions=tuple(actions),
                   guards=frozenset(guards))


def _matches(fact: Any, args: Sequence[str]) -> bool:
    return all(f in (WILDCARD, a) for f, a in zip(fact.args, args, strict=False))


def _choices(clauses: Iterable[tuple[Atom, ...]]) -> list[tuple[Atom, ...]]:
    """The conjunctions of negated atoms equivalent to "every clause is false somewhere":
    one atom picked from each clause (a clause is "not all of these hold"), without
    repeats and without sets that contain another. An empty clause (an unconditional
    fact) leaves no choice. Obstruction facts are one-atom clauses, so for them this is
    the single set of their conditions, as before failure facts existed."""
    kept = sorted({c for c in clauses}, key=lambda c: (len(c), c))
    minimal: list[tuple[Atom, ...]] = []
    for c in kept:            # a clause that contains another is implied by it
        if not any(set(m) <= set(c) for m in minimal):
            minimal.append(c)
    if any(not c for c in minimal):
        return []
    sets: list[frozenset[Atom]] = [frozenset()]
    for c in minimal:
        sets = list({s | {a} for s in sets for a in c})
    sets = sorted(set(sets), key=lambda s: (len(s), sorted(s)))
    out: list[frozenset[Atom]] = []
    for s in sets:
        if not any(o <= s for o in out):
            out.append(s)
    return [tuple(sorted(s)) for s in out]
