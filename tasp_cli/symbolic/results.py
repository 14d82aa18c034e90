"""What solving returns: a status (never None), the plan in the user's terms, statistics.

A plan step keeps the skill's declared arguments (``Erase(b1, e1, p_b1)``) apart from the
hidden symbols the compiler added (GoTo's ``from``, a placement slot), which refinement
needs and people do not. ``action`` is the PDDL schema that was used (a navigation variant
or an obstruction copy), for the record only: simulation resolves a step by skill.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from tasp_cli.symbolic.ir import GroundStep


class SolveStatus(StrEnum):
    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    ERROR = "error"


@dataclass(frozen=True)
class PlanStep:
    skill: str
    args: tuple[str, ...]
    symbols: tuple[tuple[str, str], ...] = ()
    action: str = ""

    @property
    def ground(self) -> GroundStep:
        return GroundStep(self.skill, (*self.args, *(v for _, v in self.symbols)))

    def __str__(self) -> str:
        return f"{self.skill}({', '.join(self.args)})"

    def pddl(self) -> str:
        return " ".join([self.action or self.skill.lower(), *self.args,
                         *(v for _, v in self.symbols)])

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"skill": self.skill, "args": list(self.args)}
        if self.symbols:
            out["symbols"] = dict(self.symbols)
        out["pddl"] = self.pddl()
        return out


@dataclass(frozen=True)
class SolveStats:
    """``compile_s``: task -> PDDL (or unified-planning problem); ``solve_s``: the engine
    calls plus shortening; ``calls``: engine calls; ``shortened_from``: the satisficing
    plan's length before shortening, when shortening removed something."""

    planner: str
    compile_s: float = 0.0
    solve_s: float = 0.0
    calls: int = 0
    optimal: bool = False
    shortened_from: int | None = None
    facts: int = 0

    def to_json(self) -> dict[str, Any]:
        return {"planner": self.planner, "compile_s": round(self.compile_s, 4),
                "solve_s": round(self.solve_s, 4), "calls": self.calls,
                "optimal": self.optimal, "shortened_from": self.shortened_from,
                "obstruction_facts": self.facts}


@dataclass(frozen=True)
class SolveResult:
    status: SolveStatus
    plan: tuple[PlanStep, ...] = ()
    stats: SolveStats = field(default_factory=lambda: SolveStats(planner=""))
    reason: str = ""
    #: on UNSOLVABLE: per unreachable goal literal, the missing precondition and a hint
    unreachable: tuple[dict[str, str], ...] = ()
    #: the sum of the steps' skill costs (the plan length when every cost is 1)
    cost: float = 0.0

    @property
    def solved(self) -> bool:
        return self.status is SolveStatus.SOLVED

    def no_plan_error(self) -> Any:
        """The exit-3 error, its details the unreachable goal literals."""
        from tasp_cli.errors import NoTaskPlanError

        err = NoTaskPlanError(self.reason or "no task plan exists")
        err.details = {"unreachable": [dict(u) for u in self.unreachable]}
        return err

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"status": self.status.value,
                               "plan": [{"step": i, **s.to_json()}
                                        for i, s in enumerate(self.plan, 1)],
                               "length": len(self.plan), "cost": round(self.cost, 6),
                               "stats": self.stats.to_json()}
        if self.reason:
            out["reason"] = self.reason
        return out
