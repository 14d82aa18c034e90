"""The outcome of a simulation run: per step, and for the whole run.

Why statuses and not booleans: a step can fail before the skill runs (it was not in
the initiation envelope: ``precondition_failure``), while it runs (a motion collides,
the skill reports failure: ``execution_failure``) or after (the termination envelope
or a classifier says the effect is not there: ``postcondition_failure``). The run
stops at the first failed step and says which step, which skill and why.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from tasp_cli.errors import ExitCode, UserError
from tasp_cli.skills.protocol import Status


@dataclass
class StepReport:
    index: int
    skill: str
    args: list[str]
    status: Status = Status.SUCCESS
    reason: str = ""
    #: which motions were re-planned against observed poses (head, tail, navigate)
    replanned: list[str] = field(default_factory=list)
    checks: dict[str, Any] = field(default_factory=dict)
    data: dict[str, Any] = field(default_factory=dict)
    sim_time_s: float = 0.0
    wall_s: float = 0.0
    #: the traceback when skill or classifier code raised (skills/boundary.py)
    traceback: str = ""

    @property
    def ok(self) -> bool:
        return self.status is Status.SUCCESS

    def label(self) -> str:
        return f"step {self.index + 1} {self.skill}({', '.join(self.args)})"

    def to_json(self) -> dict[str, Any]:
        return {"step": self.index + 1, "skill": self.skill, "args": self.args,
                "status": str(self.status), "reason": self.reason,
                "replanned": self.replanned, "checks": self.checks, "data": self.data,
                "sim_time_s": round(self.sim_time_s, 3), "wall_s": round(self.wall_s, 3),
                **({"traceback": self.traceback} if self.traceback else {})}


@dataclass
class RunReport:
    problem: str
    bundle: str
    seed: int
    perturb: float
    steps: list[StepReport] = field(default_factory=list)
    goal: dict[str, bool] = field(default_factory=dict)
    untrusted: list[str] = field(default_factory=list)
    displaced: dict[str, list[float]] = field(default_factory=dict)
    records: list[str] = field(default_factory=list)
    #: demonstrations recorded by this run (--record-demos)
    demos: int = 0
    wall_s: float = 0.0

    @property
    def failed(self) -> StepReport | None:
        return next((s for s in self.steps if not s.ok), None)

    @property
    def goal_holds(self) -> bool:
        return all(self.goal.values())

    @property
    def success(self) -> bool:
        return self.failed is None and self.goal_holds

    @property
    def status(self) -> str:
        f = self.failed
        if f is not None:
            return str(f.status)
        return "success" if self.goal_holds else "goal_not_reached"

    def summary(self) -> str:
        f = self.failed
        if f is not None:
            return f"{f.label()} failed ({f.status}): {f.reason}"
        if not self.goal_holds:
            bad = [k for k, v in self.goal.items() if not v]
            return "every step succeeded but the goal does not hold: " + ", ".join(bad)
        return f"all {len(self.steps)} steps succeeded; the goal holds"

    def to_json(self) -> dict[str, Any]:
        f = self.failed
        return {"status": self.status, "problem": self.problem, "bundle": self.bundle,
                "seed": self.seed, "perturb": self.perturb, "message": self.summary(),
                "failed_step": f.index + 1 if f is not None else None,
                "goal": self.goal, "steps": [s.to_json() for s in self.steps],
                "untrusted_code_run": self.untrusted, "displaced": self.displaced,
                "records": self.records, "demos": self.demos,
                "wall_s": round(self.wall_s, 3)}


class ExecutionFailed(UserError):
    """A step failed in simulation, or the goal does not hold at the end (exit 4: the
    plan did not work out geometrically at execution)."""

    exit_code = ExitCode.REFINEMENT_FAILED

    def __init__(self, report: RunReport) -> None:
        super().__init__(report.summary())
        self.report = report
        f = report.failed
        self.kind = str(f.status) if f is not None else "goal_not_reached"
        self.details = ({"step": f.index + 1, "skill": f.skill, "args": f.args,
                         "status": str(f.status), "reason": f.reason} if f is not None else
                        {"goal_not_holding": [k for k, v in report.goal.items() if not v]})
