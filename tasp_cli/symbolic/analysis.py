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
from tasp_cli.symbolic.explain import (
    Hints,
    Unreachable,
    explain,
    relaxed_ok,
    relaxed_state,
)
from tasp_cli.symbolic.ir import (
    Action,
    GroundStep,
    State,
    Task,
    apply,
    goal_holds,
    holds,
    rebind,
    trace,
)

# ------------------------------------------------------------------- shortening


def _without(task: Task, plan: Sequence[GroundStep], i: int, state: State
             ) -> list[GroundStep] | None:
    """Drop step ``i`` and every later step that is no longer applicable; the result if it
    still reaches the goal. ``state`` is the state before step ``i``."""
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
    states = trace(task, out)
    while i < len(out) and i < len(states):
        shorter = _without(task, out, i, states[i])
        if shorter is not None and len(shorter) < len(out):
            out = shorter
            states = states[:i + 1] + trace(task, out[i:], states[i])[1:]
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
    relaxed = relaxed_state(task)
    if relaxed is None:
        return None
    _, true, false = relaxed
    return [g for g in task.goal if not relaxed_ok(task, g, {}, true, false)]


def explain_unsolvable(task: Task, hints: Hints | None = None
                       ) -> tuple[str, list[Unreachable]]:
    """The reason for exit 3, in words, and per unreachable goal literal what to fix."""
    why = explain(task, hints or Hints({}, {})) or []
    missing = unachievable(task)
    if missing:
        lits = ", ".join(f"'{g}'" for g in missing)
        return (f"no task plan: no skill achieves the goal literal{'s' if len(missing) > 1 else ''}"
                f" {lits}, and {'they are' if len(missing) > 1 else 'it is'} false in the "
                "initial state" + _hints(why)), why
    if why:
        return "no task plan: " + "; ".join(u.describe() for u in why), why
    return _generic(task), why


def _hints(why: list[Unreachable]) -> str:
    return "".join(f" ({u.hint})" for u in why if u.missing == u.goal)


def _generic(task: Task) -> str:
    relaxed = relaxed_unreachable(task)
    if relaxed:
        lits = ", ".join(f"'{g}'" for g in relaxed)
        return ("no task plan: the goal is unreachable from the initial state; no sequence of "
                f"skills reaches {lits}, even ignoring effects that undo facts")
    return ("no task plan: the goal is unreachable from the initial state (its literals are "
            "reachable, but not all together)")
