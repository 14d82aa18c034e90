"""Why there is no task plan: per unreachable goal literal, the precondition to fix.

Why backward from the goal over the relaxed analysis: Fast Downward only says the task
is unsolvable, and "no sequence of skills reaches 'not dirty(b1)'" leaves the user to
read every precondition. The delete relaxation (effects never undo facts) tells which
atoms can ever hold; walking back from an unreachable goal literal through the skills
that would produce it, the atoms that can never hold form a closure. In it, the atom to
name is the one an initial fact would have to provide: one a derived predicate missing
from ``derive:`` would have given (the common slip), else one no skill's effect
provides, else the first of a cycle (every skill that makes it true needs it first).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from tasp_cli.manifest.literals import Lit
from tasp_cli.symbolic.ir import Action, Atom, Task, ground

#: Above this many ground actions the analysis is skipped (the generic reason stands).
GROUNDING_LIMIT = 200_000


@dataclass(frozen=True)
class Unreachable:
    """One goal literal no plan reaches, the first missing precondition, and a hint."""

    goal: str
    missing: str          # the atom no initial fact or effect provides
    needed_by: str        # the skill step whose precondition it is ("" for the goal)
    hint: str

    def describe(self) -> str:
        where = f" (a precondition of {self.needed_by})" if self.needed_by else ""
        if self.missing == self.goal:
            return f"'{self.goal}' cannot be reached: {self.hint}"
        return f"'{self.goal}' cannot be reached: it needs '{self.missing}'{where}; {self.hint}"

    def to_json(self) -> dict[str, str]:
        return {"goal": self.goal, "missing": self.missing, "needed_by": self.needed_by,
                "hint": self.hint}


@dataclass(frozen=True)
class Hints:
    """What the manifest and problem say about predicates (from the compiler)."""

    kinds: Mapping[str, str]                        # predicate -> symbolic|derived|...
    underived: Mapping[str, frozenset[Atom]]        # derived, not in derive: -> its facts


def _atom_str(atom: Atom) -> str:
    return f"{atom[0]}({', '.join(atom[1:])})"


def relaxed_state(task: Task) -> tuple[list[tuple[Action, tuple[str, ...]]], set[Atom],
                                       set[Atom]] | None:
    """Ground actions, atoms that can become true, atoms that can become false."""
    ground_actions = []
    total = 0
    for action in task.actions:
        n = 1
        for p in action.params:
            n *= len(task.objects_of(p.type))
        total += n
        if total > GROUNDING_LIMIT:
            return None
        ground_actions.extend((action, tuple(args)) for args in task.groundings(action))
    true, false = set(task.init), set()
    pending, changed = list(ground_actions), True
    while changed:
        changed, rest = False, []
        for action, args in pending:
            b = action.binding(args)
            if all(relaxed_ok(task, lit, b, true, false) for lit in action.pre):
                for lit in action.eff:
                    (false if lit.negated else true).add(ground(lit, b))
                changed = True
            else:
                rest.append((action, args))
        pending = rest
    return ground_actions, true, false


def relaxed_ok(task: Task, lit: Lit, b: Mapping[str, str], true: set[Atom],
               false: set[Atom]) -> bool:
    atom = ground(lit, b)
    return (atom not in task.init or atom in false) if lit.negated else atom in true


Need = tuple[Atom, bool]        # an atom, and whether it is needed false
Producers = Mapping[Need, list[tuple[Action, tuple[str, ...]]]]


def explain(task: Task, hints: Hints) -> list[Unreachable] | None:
    """Every relaxed-unreachable goal literal explained; None when too large to ground."""
    relaxed = relaxed_state(task)
    if relaxed is None:
        return None
    ground_actions, true, false = relaxed
    producers: dict[Need, list[tuple[Action, tuple[str, ...]]]] = {}
    for action, args in ground_actions:
        b = action.binding(args)
        for lit in action.eff:
            producers.setdefault((ground(lit, b), lit.negated), []).append((action, args))
    return [_explain_goal(task, hints, g, producers, true, false) for g in task.goal
            if not relaxed_ok(task, g, {}, true, false)]


def _need_str(need: Need) -> str:
    return ("not " if need[1] else "") + _atom_str(need[0])


def _explain_goal(task: Task, hints: Hints, goal: Lit, producers: Producers,
                  true: set[Atom], false: set[Atom]) -> Unreachable:
    """Walk back from ``goal`` breadth first; name what an initial fact must give."""
    start: Need = (ground(goal, {}), goal.negated)
    closure: list[tuple[Need, str]] = [(start, "")]
    seen = {start}
    i = 0
    while i < len(closure):
        cur, _ = closure[i]
        i += 1
        for action, args in producers.get(cur, []):
            b = action.binding(args)
            step = f"{action.skill}({', '.join(args[:action.declared])})"
            for lit in action.pre:
                nxt = (ground(lit, b), lit.negated)
                if relaxed_ok(task, lit, b, true, false) or nxt in seen:
                    continue
                seen.add(nxt)
                closure.append((nxt, step))
    g = str(goal)
    for (a, neg), step in closure:                # a derived predicate left out of derive:
        if not neg and a in hints.underived.get(a[0], ()):
            return Unreachable(g, _atom_str(a), step,
                               f"no initial fact provides it: '{a[0]}' is derived from the "
                               f"geometry, but the problem's 'derive:' does not list it "
                               f"(add derive: ['{a[0]}'])")
    for need, step in closure:
        if not producers.get(need):
            return Unreachable(g, _need_str(need), step, _no_producer_hint(task, hints, need))
    need, step = closure[-1]                      # a cycle: the deepest need
    return Unreachable(g, _need_str(need), step,
                       f"no initial fact provides it, and every skill that makes it "
                       f"{'false' if need[1] else 'true'} needs it first: "
                       f"{_initial_hint(hints, need[0])}")


def _no_producer_hint(task: Task, hints: Hints, need: Need) -> str:
    atom, negated = need
    if negated:
        return (f"it holds initially and no skill's effect makes '{atom[0]}' false for "
                f"these arguments")
    sets = any(lit.predicate == atom[0] and not lit.negated
               for action in task.actions for lit in action.eff)
    if not sets:
        return (f"no initial fact provides it and no skill's effects set '{atom[0]}': "
                f"{_initial_hint(hints, atom)}")
    return (f"no initial fact provides it and the skills that set '{atom[0]}' never take "
            f"these arguments: {_initial_hint(hints, atom)}")


def _initial_hint(hints: Hints, atom: Atom) -> str:
    kind = hints.kinds.get(atom[0], "symbolic")
    if kind == "derived":
        return (f"'{atom[0]}' is derived from the geometry and the initial poses do not "
                f"make '{_atom_str(atom)}' true (check the objects' poses)")
    if kind == "classifier":
        return f"'{atom[0]}' is a classifier: add '{_atom_str(atom)}' to the problem's 'init:'"
    return f"add '{_atom_str(atom)}' to the problem's 'init:' if it holds at the start"
