"""Plan shortening and "why is there no plan": analyses on the task model itself.

Why our own code and not the planner's: Fast Downward says only *that* a task is
unsolvable; the user needs to know *which* goal literal no skill can achieve (exit 3 names
it). And a satisficing plan with detours is shortened by simulating candidate plans, which
needs no planner call.
"""

from __future__ import annotations

from collections.abc import Sequence

from tasp_cli.manifest.common import param_ref
from tasp_cli.manifest.literals import Lit
from tasp_cli.symbolic.ir import (
    Action,
    GroundStep,
    Task,
    apply,
    goal_holds,
    ground,
    holds,
    rebind,
    simulate,
)

#: Above this many ground actions the relaxed reachability analysis is skipped.
GROUNDING_LIMIT = 200_000


# ------------------------------------------------------------------- shortening


def _without(task: Task, plan: Sequence[GroundStep], i: int) -> list[GroundStep] | None:
    """Drop step ``i`` and every later step that is no longer applicable; the result if it
    still reaches the goal."""
    state, failed = simulate(task, plan[:i])
    if failed is not None:
        return None
    kept = list(plan[:i])
    for step in plan[i + 1:]:
        found = rebind(task, step, state)
        if found is None:
            continue
        action, step = found
        state = apply(action, step.args, state)
        kept.append(step)
    return kept if goal_holds(task.goal, state) else None


def shorten(task: Task, plan: Sequence[GroundStep]) -> list[GroundStep]:
    """Greedy action elimination: remove each action (and what only it enabled) while the
    plan stays valid. Removes the detours of satisficing search; never lengthens a plan."""
    out = list(plan)
    i = 0
    while i < len(out):
        shorter = _without(task, out, i)
        if shorter is not None and len(shorter) < len(out):
            out = shorter
        else:
            i += 1
    return out


# -------------------------------------------------------------- unsolvability


def _may_produce(task: Task, action: Action, eff: Lit, goal: Lit) -> bool:
    if eff.predicate != goal.predicate or eff.negated != goal.negated:
        return False
    types = {param_ref(p.name): p.type for p in action.params}
    for e, g in zip(eff.args, goal.args, strict=True):
        if e in types:
            if g not in task.objects or not task.is_a(g, types[e]):
                return False
        elif e != g:
            return False
    return True


def unachievable(task: Task) -> list[Lit]:
    """Goal literals false in the initial state that no action's effect can make true."""
    return [g for g in task.goal if not holds(g, task.init) and not any(
        _may_produce(task, a, e, g) for a in task.actions for e in a.eff)]


def relaxed_unreachable(task: Task) -> list[Lit] | None:
    """Goal literals not reachable even ignoring that effects undo facts (delete
    relaxation, with 'can become false' tracked for negative conditions). None when the
    task is too large to ground."""
    ground_actions = []
    total = 0
    for action in task.actions:
        n = 1
        for p in action.params:
            n *= len(task.objects_of(p.type))
        total += n
        if total > GROUNDING_LIMIT:
            return None
        ground_actions.extend((action, args) for args in task.groundings(action))
    true = set(task.init)
    falsifiable: set[tuple[str, ...]] = set()

    def ok(lit: Lit, b: dict[str, str]) -> bool:
        atom = ground(lit, b)
        return atom not in task.init or atom in falsifiable if lit.negated else atom in true

    pending = list(ground_actions)
    changed = True
    while changed:
        changed = False
        rest = []
        for action, args in pending:
            b = action.binding(args)
            if all(ok(lit, b) for lit in action.pre):
                for lit in action.eff:
                    (falsifiable if lit.negated else true).add(ground(lit, b))
                changed = True
            else:
                rest.append((action, args))
        pending = rest
    return [g for g in task.goal if not ok(g, {})]


def explain_unsolvable(task: Task) -> str:
    """The reason for exit 3, in words."""
    missing = unachievable(task)
    if missing:
        lits = ", ".join(f"'{g}'" for g in missing)
        return (f"no task plan: no skill achieves the goal literal{'s' if len(missing) > 1 else ''}"
                f" {lits}, and {'they are' if len(missing) > 1 else 'it is'} false in the "
                "initial state")
    relaxed = relaxed_unreachable(task)
    if relaxed:
        lits = ", ".join(f"'{g}'" for g in relaxed)
        return ("no task plan: the goal is unreachable from the initial state; no sequence of "
                f"skills reaches {lits}, even ignoring effects that undo facts")
    return ("no task plan: the goal is unreachable from the initial state (its literals are "
            "reachable, but not all together)")
