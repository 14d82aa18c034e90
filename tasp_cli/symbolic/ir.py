"""The task level as plain data, and its semantics: the one model every other module shares.

Why an intermediate representation of our own rather than the unified-planning objects:
the compiler, the obstruction transform, plan shortening, the "why is there no plan"
analysis and replanning from a mid-plan state all need to *simulate* actions, and doing so
on small frozen dataclasses is fast, deterministic and free of unified-planning's 1 s engine
import. unified-planning sees this model only when PDDL is written (``pddl.py``).

Conventions: a ground atom is a tuple ``(predicate, arg, ...)``; a state is a frozenset of
the atoms that hold (closed world). Lifted literals are manifest ``Lit`` objects whose
arguments are ``?param`` or object names. Every collection that is ever emitted is ordered
by construction or sorted, so output never depends on ``PYTHONHASHSEED``.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field

from tasp_cli.manifest.common import param_ref
from tasp_cli.manifest.literals import Lit

Atom = tuple[str, ...]
State = frozenset[Atom]

#: The root type. unified-planning writes it as ``object_`` under PDDL's own ``object``.
ROOT = "object"


@dataclass(frozen=True)
class Param:
    name: str
    type: str


@dataclass(frozen=True)
class Action:
    """One action schema. ``params[:declared]`` are the skill's own parameters in YAML order;
    the rest are hidden symbols the compiler added (GoTo's origin, a placement slot)."""

    name: str
    skill: str
    params: tuple[Param, ...]
    declared: int
    pre: tuple[Lit, ...]
    eff: tuple[Lit, ...]
    #: the skill's ``cost:`` (plan quality is the sum of the steps' costs)
    cost: float = 1.0

    def binding(self, args: Sequence[str]) -> dict[str, str]:
        return {param_ref(p.name): a for p, a in zip(self.params, args, strict=True)}


@dataclass(frozen=True)
class Task:
    """A typed STRIPS task with negative preconditions.

    ``types`` maps each type to its parent (``None`` for children of the root);
    ``statics`` are predicates no action changes (navigation links, obstruction guards);
    ``guards`` are the predicates the obstruction transform added, which are not part of a
    symbolic state handed between problems.
    """

    name: str
    types: Mapping[str, str | None]
    predicates: Mapping[str, tuple[str, ...]]
    objects: Mapping[str, str]
    actions: tuple[Action, ...]
    init: State
    goal: tuple[Lit, ...]
    guards: frozenset[str] = frozenset()
    skill_params: Mapping[str, tuple[str, ...]] = field(default_factory=dict)

    # ------------------------------------------------------------------ typing

    def ancestors(self, t: str) -> list[str]:
        out = [t]
        while t != ROOT:
            t = self.types.get(t) or ROOT
            out.append(t)
        return out

    def is_a(self, obj: str, t: str) -> bool:
        return t in self._kinds[obj]

    def objects_of(self, t: str) -> list[str]:
        """Every object of type ``t`` or a subtype, sorted by name."""
        return list(self._of_type.get(t, ()))

    @functools.cached_property
    def _kinds(self) -> dict[str, frozenset[str]]:
        """Each object's type and its ancestors: ``is_a`` is asked millions of times
        when plans are shortened or steps re-bound."""
        return {o: frozenset(self.ancestors(t)) for o, t in self.objects.items()}

    @functools.cached_property
    def _of_type(self) -> dict[str, tuple[str, ...]]:
        """The objects of each type that has any (its subtypes' included), sorted."""
        out: dict[str, list[str]] = {}
        for o in sorted(self.objects):
            for t in self._kinds[o]:
                out.setdefault(t, []).append(o)
        return {t: tuple(os) for t, os in out.items()}

    def actions_of(self, skill: str) -> list[Action]:
        return list(self._by_skill.get(skill, ()))

    @functools.cached_property
    def _by_skill(self) -> dict[str, list[Action]]:
        out: dict[str, list[Action]] = {}
        for a in self.actions:
            out.setdefault(a.skill, []).append(a)
        return out

    def action(self, name: str) -> Action:
        for a in self.actions:
            if a.name == name:
                return a
        raise KeyError(name)

    def groundings(self, action: Action) -> Iterator[tuple[str, ...]]:
        """Type-correct argument tuples of ``action`` in a fixed (sorted) order."""
        return itertools.product(*(self.objects_of(p.type) for p in action.params))

    def static_predicates(self) -> frozenset[str]:
        changed = {lit.predicate for a in self.actions for lit in a.eff}
        return frozenset(p for p in self.predicates if p not in changed)

    def possible_groundings(self, action: Action, statics: frozenset[str]
                            ) -> list[tuple[str, ...]]:
        """The type-correct argument tuples of ``action`` whose static preconditions
        hold in ``init`` (sorted, the order of ``groundings``).

        Why: no state makes the others applicable, so whatever is encoded per grounding
        (the obstruction guards) need not mention them. A join over the static atoms, not a
        filter of the product: a place-to-place link of N places has O(N) atoms where the
        product of its parameters has O(N^2) tuples, a door copy of GoTo O(N^3) in all."""
        pos = [lit for lit in action.pre if not lit.negated and lit.predicate in statics]
        neg = [lit for lit in action.pre if lit.negated and lit.predicate in statics]
        return self.matching(action, pos, neg, self.init)

    def matching(self, action: Action, pos: Sequence[Lit], neg: Sequence[Lit],
                 state: State, fixed: Sequence[str] = ()) -> list[tuple[str, ...]]:
        """The type-correct argument tuples of ``action`` (starting with ``fixed``) under
        which every literal of ``pos`` is in ``state`` and none of ``neg`` is; sorted.
        The positive literals are joined against the state's atoms, the parameters they
        leave free range over their type."""
        names = [param_ref(p.name) for p in action.params]
        slot = {n: i for i, n in enumerate(names)}
        atoms = _by_predicate(state)
        partial: list[dict[int, str]] = [dict(enumerate(fixed))]
        for lit in sorted(pos, key=lambda lit: len(atoms.get(lit.predicate, ()))):
            partial = [b for b0 in partial for args in atoms.get(lit.predicate, ())
                       if (b := _unify(lit.args, args, slot, b0)) is not None]
            if not partial:
                return []
        out: set[tuple[str, ...]] = set()
        for b in partial:
            free = [self.objects_of(p.type) if i not in b else [b[i]]
                    for i, p in enumerate(action.params)]
            for args in itertools.product(*free):
                if all(self.is_a(a, p.type) for a, p in zip(args, action.params,
                                                             strict=True)) and not any(
                        ground(lit, dict(zip(names, args, strict=True))) in state
                        for lit in neg):
                    out.add(tuple(args))
        return sorted(out)


@functools.lru_cache(maxsize=64)
def _by_predicate(state: State) -> dict[str, tuple[Atom, ...]]:
    """A state's atoms by predicate, arguments only (a frozenset caches its hash, so a
    state re-bound against many schemas is indexed once)."""
    out: dict[str, list[Atom]] = {}
    for atom in sorted(state):
        out.setdefault(atom[0], []).append(atom[1:])
    return {k: tuple(v) for k, v in out.items()}


def _unify(lits: Sequence[str], args: Sequence[str], slot: Mapping[str, int],
           b: dict[int, str]) -> dict[int, str] | None:
    """``b`` extended so that the lifted arguments ``lits`` read as ``args``, or None."""
    if len(lits) != len(args):
        return None
    out = dict(b)
    for lifted, value in zip(lits, args, strict=True):
        i = slot.get(lifted)
        if i is None:
            if lifted != value:                 # a constant
                return None
        elif out.setdefault(i, value) != value:
            return None
    return out


def ground(lit: Lit, binding: Mapping[str, str]) -> Atom:
    return (lit.predicate, *(binding.get(a, a) for a in lit.args))


def holds(lit: Lit, state: State, binding: Mapping[str, str] | None = None) -> bool:
    return (ground(lit, binding or {}) in state) != lit.negated


def applicable(action: Action, args: Sequence[str], state: State) -> bool:
    b = action.binding(args)
    return all(holds(lit, state, b) for lit in action.pre)


def apply(action: Action, args: Sequence[str], state: State) -> State:
    """Deletes first, then adds (PDDL semantics: an add wins over a delete of the same atom)."""
    b = action.binding(args)
    dels = {ground(lit, b) for lit in action.eff if lit.negated}
    adds = {ground(lit, b) for lit in action.eff if not lit.negated}
    return frozenset((state - dels) | adds)


def goal_holds(goal: Iterable[Lit], state: State) -> bool:
    return all(holds(lit, state) for lit in goal)


@dataclass(frozen=True)
class GroundStep:
    """A skill with all its arguments, declared ones first, as the simulator sees it."""

    skill: str
    args: tuple[str, ...]


def step_action(task: Task, step: GroundStep, state: State) -> Action | None:
    """The schema that executes ``step`` in ``state``: navigation variants and obstruction
    copies of one skill have the same effects and partition its groundings, so at most one
    schema's precondition matters and any applicable one is the right one."""
    if any(a not in task.objects for a in step.args):
        return None
    for action in task.actions_of(step.skill):
        if len(action.params) != len(step.args) or not all(
                task.is_a(a, p.type) for a, p in zip(step.args, action.params, strict=True)):
            continue
        if applicable(action, step.args, state):
            return action
    return None


def rebind(task: Task, step: GroundStep, state: State) -> tuple[Action, GroundStep] | None:
    """``step`` as given if it applies, else the same skill with the same declared
    arguments and other hidden symbols (GoTo from wherever the robot now is): what plan
    shortening needs when it removes a step that fixed a later step's origin."""
    action = step_action(task, step, state)
    if action is not None:
        return action, step
    for action in task.actions_of(step.skill):
        declared = step.args[:action.declared]
        if len(declared) != action.declared or any(a not in task.objects for a in declared):
            continue
        # what the declared arguments alone decide is checked first: no hidden symbol
        # can make it hold (most copies of a skill fail here, at the cost of a lookup)
        bound = {param_ref(p.name): a
                 for p, a in zip(action.params[:action.declared], declared, strict=True)}
        hidden = {param_ref(p.name) for p in action.params[action.declared:]}
        if not all(holds(lit, state, bound) for lit in action.pre
                   if hidden.isdisjoint(lit.args)):
            continue
        pos = [lit for lit in action.pre if not lit.negated]
        neg = [lit for lit in action.pre if lit.negated]
        found = task.matching(action, pos, neg, state, declared)
        if found:
            return action, GroundStep(step.skill, found[0])
    return None


def simulate(task: Task, steps: Sequence[GroundStep], state: State | None = None,
             ) -> tuple[State, int | None]:
    """Run ``steps`` from ``state`` (default: the initial state). Returns the state reached
    and the index of the first inapplicable step (None when every step applied)."""
    states = trace(task, steps, state)
    return states[-1], (None if len(states) > len(steps) else len(states) - 1)


def trace(task: Task, steps: Sequence[GroundStep], state: State | None = None
          ) -> list[State]:
    """The state before each of ``steps`` (and after the last) from ``state`` (default:
    the initial state), as far as the steps apply."""
    cur = task.init if state is None else state
    out = [cur]
    for step in steps:
        action = step_action(task, step, cur)
        if action is None:
            break
        cur = apply(action, step.args, cur)
        out.append(cur)
    return out


def valid_plan(task: Task, steps: Sequence[GroundStep]) -> bool:
    final, failed = simulate(task, steps)
    return failed is None and goal_holds(task.goal, final)
