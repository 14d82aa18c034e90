"""The checks around each skill: is the robot in the initiation envelope, did the
skill's effects happen, does the goal hold.

Why derive the checks from the envelope and not from predicate names: ``holding`` or
``hand_empty`` are the manifest author's words, but the envelope says what is
geometrically true. A tool frame on a held object means the object must be in that
hand; an ``attach`` change means the object must not be held before and must be
after; a ``detach`` that it must be and then rest; a ``model`` change that the object
ends in that state (for a sim model: its joint nearest that state's value).
Predicates of kind ``classifier`` are asked of the executor, before (preconditions)
and after (effects) the skill; other predicates are symbolic bookkeeping the plan
already validated.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from tasp_cli.manifest.literals import Lit
from tasp_cli.simulate.executor import Executor, SkillCall
from tasp_cli.simulate.observation import Observation


def _ground(lit: Lit, binding: dict[str, str]) -> list[str]:
    return [binding.get(a, a) for a in lit.args]


def classifier_entry(manifest: Any, predicate: str) -> str | None:
    spec = manifest.predicate(predicate)
    return spec.classifier if spec is not None and spec.kind == "classifier" else None


def classifier_literals(manifest: Any, literals: Sequence[Lit], binding: dict[str, str]
                        ) -> list[tuple[str, str, list[str], bool]]:
    """(predicate, entry, ground args, must be true) for the classifier literals."""
    out = []
    for lit in literals:
        entry = classifier_entry(manifest, lit.predicate)
        if entry is not None:
            out.append((lit.predicate, entry, _ground(lit, binding), not lit.negated))
    return out


def text(pred: str, args: list[str], positive: bool) -> str:
    s = f"{pred}({', '.join(args)})"
    return s if positive else f"not {s}"


def check_classifiers(executor: Executor, manifest: Any, literals: Sequence[Lit],
                      binding: dict[str, str]) -> tuple[dict[str, bool], str]:
    """Evaluate classifier literals; (literal -> holds, first failure message)."""
    results: dict[str, bool] = {}
    why = ""
    for pred, entry, args, positive in classifier_literals(manifest, literals, binding):
        value = executor.classify(pred, entry, args)
        ok = value == positive
        results[text(pred, args, positive)] = ok
        if not ok and not why:
            why = f"{text(pred, args, positive)} does not hold ({pred} is {value})"
    return results, why


def kinematic_preconditions(call: SkillCall, obs: Observation) -> str:
    """What the envelope requires of the hands before the skill; '' if it holds."""
    held = {o: g for o, (g, _) in obs.held.items()}
    if call.tool is not None and held.get(call.tool[0]) != call.group:
        return (f"the skill uses the tool frame '{call.tool[1]}' of {call.tool[0]}, which "
                f"{call.group} does not hold")
    for ch in call.changes:
        if ch["kind"] == "attach":
            if ch["object"] in held:
                return f"{ch['object']} is already held by {held[ch['object']]}"
            if ch["group"] in held.values():
                busy = next(o for o, g in held.items() if g == ch["group"])
                return f"{ch['group']} is not free (it holds {busy})"
        elif ch["kind"] == "detach" and ch["object"] not in held:
            return f"{ch['object']} is not held, so it cannot be put down"
    return ""


def effects(call: SkillCall, obs: Observation, contacts: dict[str, bool]) -> str:
    """The nominal geometric effects, checked after the skill; '' if all are there.
    ``contacts`` says, per detached object, whether it rests on its target surface."""
    held = {o: g for o, (g, _) in obs.held.items()}
    for ch in call.changes:
        kind, obj = ch["kind"], ch["object"]
        if kind == "attach" and held.get(obj) != ch["group"]:
            return f"{obj} is not in {ch['group']}'s hand after the grasp"
        if kind == "detach":
            if obj in held:
                return f"{obj} is still held"
            if ch.get("onto") and not contacts.get(obj, False):
                return f"{obj} does not rest on {ch['onto']}"
        if kind == "model" and obs.models.get(obj) != ch["to"]:
            return f"{obj} is {obs.models.get(obj)}, not {ch['to']}"
    return ""
