"""Turn a refinement failure into facts for the task level.

Two kinds (docs/refinement.md): an *obstruction* fact when blame found a changeable
object whose other state frees the step ("while o is in s, g is blocked"), and a
*failure* fact when the step failed for every sample and back-jump and nothing was to
blame: "g is infeasible while C", where C is the part of the symbolic state before the
step that the task level can change and that the step's geometry depends on.

Which atoms go into C, and why:
- what the robot holds other than the step's own objects (``attached``): a held object
  and the arm holding it are in the way of, or take the arm needed by, the step (the
  right hand holding the jar while the left spreads);
- where the robot stands (the navigation place predicate), unless the step's own
  preconditions fix it already (Erase(b1, e1, p_b1) requires being at p_b1);
- where the step's own movable objects stand (``unmoved``, ``rests_on``, a placement
  symbol): the same skill on the same object elsewhere is another question;
- the grasp family the step's own held objects were taken with (``held_with``, when
  the manifest names grasp families): a top grasp that keeps a later place from
  fitting under a shelf.
Left out: the pose and model of other changeable objects, because blame has just
tested them (taking them out, switching their models) and none freed the step; and
atoms the step's preconditions imply, which can never be false when it runs.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from tasp_cli.symbolic.failure import FailureFact
from tasp_cli.symbolic.ir import Atom, State, step_action


def failure_context(tp: Any, state: State, step: Any) -> tuple[Atom, ...]:
    """The conditions of a failure fact for ``step`` refined in ``state`` (see above)."""
    vocab = tp.vocab
    task = tp.task
    args = set(step.args)
    cur = frozenset(state) | {a for a in task.init if a[0] in task.guards}
    action = step_action(task, step.ground, cur)
    entailed: set[Atom] = set()
    if action is not None:
        binding = action.binding(step.ground.args)
        for lit in action.pre:
            if not lit.negated:
                entailed.add((lit.predicate, *(binding.get(a, a) for a in lit.args)))
    poses = {vocab.unmoved, vocab.rests_on, vocab.at_pose} - {None}
    out: list[Atom] = []
    for atom in sorted(state):
        if atom in entailed or atom[0] not in vocab.kinematic:
            continue
        held_other = atom[0] == vocab.attached and atom[1] not in args
        own_pose = atom[0] in poses and atom[1] in args
        own_grasp = atom[0] == vocab.held_with and atom[1] in args
        if held_other or own_pose or own_grasp or atom[0] == vocab.place_at:
            out.append(atom)
    return tuple(out)


def failure_fact(tp: Any, plan: Sequence[Any], skill_step: int, refined_step: int,
                 failure: Any, samples: int, *, whole_grounding: bool = False) -> FailureFact:
    """The failure fact for step ``skill_step`` of ``plan`` (0-based) that failed, in
    refining step ``refined_step``, for every sample of a ``samples``-per-step budget.
    ``whole_grounding`` names the hidden symbols too (a navigation step's origin: the
    walk from elsewhere is another question); otherwise the declared arguments."""
    target = plan[skill_step]
    state = tp.state_after(plan[:skill_step])
    return FailureFact(
        skill=target.skill,
        args=tuple(target.ground.args if whole_grounding else target.args),
        conditions=failure_context(tp, state, target), budget=samples,
        definite=bool(failure.diagnosis.get("definite")),
        provenance={"plan": [str(s) for s in plan], "step": skill_step,
                    "step_refined": refined_step, "reason": failure.reason,
                    "samples_per_step": samples,
                    "colliders": list(failure.colliders),
                    "reads": [c.to_json() for c in failure.reads]})


def obstruction_facts(tp: Any, plan: Sequence[Any], i: int, skill_step: int, failure: Any,
                      found: Sequence[Any]) -> list[Any]:
    """Obstruction facts for the obstructers blame ``found``. A movable obstructer is
    conditioned on the pose symbol it is at (its initial pose while unmoved, a placement
    symbol); once a skill has moved it and no symbol names where it is, on the surface
    it rests on: so an object set straight back where it blocked blocks again."""
    from tasp_cli.symbolic.obstruction import ObstructionFact, pose_symbol, support_of

    target = plan[skill_step]
    state = tp.state_after(plan[:i]) if any(o.kind == "pose" for o in found) else None
    out = []
    for o in found:
        where, kind = o.state, o.kind
        if o.kind == "pose":
            sym = pose_symbol(tp.vocab, state or (), o.obstructer)
            if sym is None:
                sym, kind = support_of(tp.vocab, state or (), o.obstructer), "support"
            if sym is None:
                continue     # back-jumping to the step that placed it helps instead
            where = sym
        out.append(ObstructionFact(
            obstructer=o.obstructer, state=where, kind=kind, skill=target.skill,
            args=tuple(target.args),
            provenance={"plan": [str(s) for s in plan], "step": skill_step,
                        "step_refined": i, "reason": failure.reason,
                        "freed_by": o.freed_by, "contacts": o.evidence.get("colliders", []),
                        "query": [list(map(list, q)) for q in failure.query],
                        **{k: o.evidence[k] for k in ("test", "with_out", "pose", "widened")
                           if k in o.evidence}}))
    return out
