"""Failure facts: "grounded skill g is infeasible while the context C holds".

Learned when a step fails for every sample and every back-jump and no changeable object
is to blame (an obstruction fact needs an obstructer; docs/refinement.md, "Failure
facts"). ``C`` is a conjunction of atoms of the kinematic projection of the symbolic
state the step was refined in (``Vocabulary.kinematic``: what each hand holds, where
the robot stands, the static models, where movables stand); an empty ``C`` makes the
fact unconditional. Like an obstruction fact it is conditional and never deleted, and
it is encoded quantifier-free: "not (c1 and c2)" is the clause "(not c1) or (not c2)",
one copy of the schema per literal (``obstruction.apply_facts``).

Unlike an obstruction fact, nothing was shown to free the step: the fact says only
that ``budget`` samples per step did not refine it in that context. So it is tied to
the budget, and refinement retries once without the facts of the smaller budget before
giving up (probabilistic completeness). A ``definite`` fact (the diagnosis proved the
step impossible: a target beyond the arm's reach from every base pose) is kept.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from tasp_cli.errors import UserError, did_you_mean
from tasp_cli.symbolic.ir import Atom, Task

WILDCARD = "*"


@dataclass(frozen=True)
class FailureFact:
    """``skill(args)`` is infeasible while every atom of ``conditions`` holds. ``budget``
    (samples per step it was refined with) and ``provenance`` do not take part in
    equality: the same fact learned twice is kept once."""

    skill: str
    args: tuple[str, ...]
    conditions: tuple[Atom, ...] = ()
    budget: int = field(default=0, compare=False)
    #: proven, not sampled: the step cannot succeed in any sample (a target beyond the
    #: arm's reach from every base pose), so no larger budget is worth retrying it with
    definite: bool = field(default=False, compare=False)
    provenance: Mapping[str, Any] = field(default_factory=dict, compare=False, hash=False)

    kind = "infeasible"

    def __str__(self) -> str:
        head = f"{self.skill}({', '.join(self.args)}) is infeasible"
        if not self.conditions:
            return head
        return head + " while " + " and ".join(
            f"{a[0]}({', '.join(a[1:])})" for a in self.conditions)

    def clause(self, _vocab: Any = None) -> tuple[Atom, ...]:
        """The atoms that may not all hold when the skill runs."""
        return self.conditions

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "skill": self.skill, "args": list(self.args),
                "conditions": [list(a) for a in self.conditions], "budget": self.budget,
                "definite": self.definite, "provenance": dict(self.provenance)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> FailureFact:
        return cls(skill=data["skill"], args=tuple(data.get("args", ())),
                   conditions=tuple(tuple(a) for a in data.get("conditions", ())),
                   budget=int(data.get("budget", 0)),
                   definite=bool(data.get("definite", False)),
                   provenance=dict(data.get("provenance", {})))


def check_failure_fact(task: Task, fact: FailureFact) -> FailureFact:
    """Reject a fact that names what the task does not have; spell the skill as the
    manifest does and sort the conditions (so equal facts compare equal)."""
    skills = {s.lower(): s for s in task.skill_params}
    skill = skills.get(fact.skill.lower())
    if skill is None:
        raise UserError(f"failure fact: unknown skill '{fact.skill}'"
                        f"{did_you_mean(fact.skill, task.skill_params)}")
    arity = max(len(a.params) for a in task.actions_of(skill))
    if len(fact.args) > arity:
        raise UserError(f"failure fact: {skill} takes {arity} argument(s) (declared and "
                        f"hidden), got {len(fact.args)}")
    for arg in fact.args:
        if arg != WILDCARD and arg not in task.objects:
            raise UserError(f"failure fact: unknown object '{arg}'"
                            f"{did_you_mean(arg, task.objects)}")
    for atom in fact.conditions:
        arity = task.predicates.get(atom[0])
        if arity is None:
            raise UserError(f"failure fact: unknown predicate '{atom[0]}'"
                            f"{did_you_mean(atom[0], task.predicates)}")
        if len(arity) != len(atom) - 1:
            raise UserError(f"failure fact: '{atom[0]}' takes {len(arity)} argument(s)")
        for arg in atom[1:]:
            if arg not in task.objects:
                raise UserError(f"failure fact: unknown object '{arg}'"
                                f"{did_you_mean(arg, task.objects)}")
    conditions = tuple(sorted(set(fact.conditions)))
    return FailureFact(skill, tuple(fact.args), conditions, fact.budget, fact.definite,
                       fact.provenance)


def matches(fact: FailureFact, args: Sequence[str]) -> bool:
    return all(f in (WILDCARD, a) for f, a in zip(fact.args, args, strict=False))
