"""The shape of ``--format json`` output, as pydantic models: the published result schema.

Why models that the writer does not use: ``result.py`` writes plain dicts (a command's
JSON must not wait for pydantic), so these models are the contract, checked the other
way round: ``tasp schema --kind result`` is generated from them, ``docs/tasp.result.schema.json``
is its copy (a test fails when it is stale), and the tests validate every command's
output, on success and on each failure exit code, against it.

The envelope is strict (no unknown keys); a command's ``data`` lists the keys scripts may
rely on and allows more (a new statistic is not a breaking change). Steps are numbered
from 1 everywhere, as the messages number them.
"""

from __future__ import annotations

import json
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

RESULT_SCHEMA_ID = "https://tasp.invalid/schema/tasp-result-1.json"

Status = Literal["ok", "internal_error", "invalid_input", "no_task_plan",
                 "refinement_failed", "time_limit", "interrupted"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class _Open(BaseModel):
    model_config = ConfigDict(extra="allow")


class Diagnostic(_Strict):
    """A located error or warning in an input file (1-based line and column)."""

    file: str | None
    line: int | None
    column: int | None
    code: str = Field(description="stable kind, e.g. 'unknown-name', 'schema', 'truthy'")
    severity: Literal["error", "warning"]
    message: str


class Failure(_Strict):
    """Why the command did not succeed: ``kind`` to switch on, ``details`` to read."""

    kind: str = Field(description="the status, or a finer kind (e.g. 'execution_failure')")
    message: str
    details: dict[str, Any] = Field(description="kind-specific diagnosis, e.g. the failed "
                                    "step (1-based), the unreachable goal literals")


class FileCheck(_Open):
    file: str
    kind: Literal["manifest", "problem"] | None
    ok: bool
    summary: str


class ValidateData(_Open):
    files: list[FileCheck]
    errors: int
    warnings: int


class CompileData(_Open):
    domain: str
    problem: str
    objects: int
    actions: int


class PlanStep(_Open):
    step: int = Field(ge=1)
    skill: str
    args: list[str]


class TaskPlanData(_Open):
    """``plan --task-only``."""

    task_only: Literal[True]
    plan: list[PlanStep]
    length: int
    stats: dict[str, Any]


class RefinedPlanData(_Open):
    """``plan`` (the whole pipeline): the bundle written and how it was found."""

    task_only: Literal[False]
    bundle: str
    problem: str
    seed: int
    plan: list[PlanStep]
    length: int
    facts: list[dict[str, Any]]
    statistics: dict[str, Any]


class InspectData(_Open):
    problem: str
    seed: int
    steps: list[PlanStep]
    checks: dict[str, Any]
    problems: list[str]


class ExportData(_Open):
    to: Literal["ros2", "foxglove"]
    out: str
    files: list[str] = Field(description="written under out, relative to it")
    messages: int
    topics: list[str]
    steps: int
    duration_s: float = Field(description="the plan's length on its clock, seconds")


class SimStep(PlanStep):
    status: str
    reason: str


class SimulateData(_Open):
    status: str = Field(description="success, goal_not_reached or the failed step's status")
    failed_step: int | None = Field(ge=1, description="1-based, as in the message")
    goal: dict[str, bool]
    steps: list[SimStep]


class SchemaData(_Open):
    kind: Literal["manifest", "result", "batch"]
    packaged_file: str = Field(description="the schema file inside the installed package, "
                               "for a `$schema=` modeline")
    schema_: dict[str, Any] = Field(alias="schema")


class InitData(_Open):
    directory: str
    files: list[str]


class LearnData(_Open):
    skill: str
    demonstrations: int = Field(ge=0)
    training: dict[str, Any] = Field(description="how the fit holds its training runs")
    held_out: dict[str, Any] = Field(description="how the fit holds the runs held out")
    written: list[str] = Field(description="files written (-o or --merge)")


class ViewData(_Open):
    """``view``: the page written."""

    bundle: str
    out: str
    bytes: int = Field(ge=0, description="size of the HTML file")
    steps: int = Field(ge=0)
    samples: int = Field(ge=1, description="time samples of the node poses")
    duration_s: float = Field(ge=0.0, description="length of the timeline")
    facts: int = Field(ge=0, description="learned facts shown")
    failed_step: int | None = Field(ge=1, description="the failed step of --report, "
                                    "1-based")


class BatchResults(_Strict):
    parquet: str
    jsonl: str


class BatchData(_Open):
    run_dir: str
    results: BatchResults = Field(description="the results table, one row per item")
    items: int = Field(ge=0, description="items in the batch")
    ran: int = Field(ge=0, description="items run by this invocation")
    skipped: int = Field(ge=0, description="items already in the table (resumed)")
    interrupted: bool
    counts: dict[str, int] = Field(description="rows by status")


def _result(command: str, data: Any) -> type[BaseModel]:
    """One envelope model per command, told apart by ``command``."""
    name = "".join(p.capitalize() for p in (command or "usage").split("-")) + "Result"
    fields: dict[str, Any] = {
        "result": (Literal[1], Field(description="version of this envelope's shape")),
        "command": (Literal[command], ...),  # type: ignore[valid-type]
        "status": (Status, ...),
        "exit_code": (int, ...),
        "message": (str, Field(description="one line for people")),
        "diagnostics": (list[Diagnostic], ...),
        "failure": (Failure | None, ...),
        "data": (data | None, ...),
    }
    from pydantic import create_model

    return create_model(name, __base__=_Strict, **fields)


#: Each command and the type of its ``data``; "" is a usage error before any command ran.
COMMANDS: dict[str, Any] = {
    "validate": ValidateData,
    "compile": CompileData,
    "plan": Annotated[TaskPlanData | RefinedPlanData, Field(discriminator="task_only")],
    "inspect": InspectData,
    "simulate": SimulateData,
    "schema": SchemaData,
    "init": InitData,
    "batch": BatchData,
    "learn-envelope": LearnData,
    "view": ViewData,
    "export": ExportData,
    "": dict[str, Any],
}


def result_schema() -> dict[str, Any]:
    from pydantic import TypeAdapter

    models = [_result(c, d) for c, d in COMMANDS.items()]
    union = Annotated[_union(models), Field(discriminator="command")]
    schema = TypeAdapter(union).json_schema(ref_template="#/$defs/{model}",
                                            by_alias=True)
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": RESULT_SCHEMA_ID,
            "title": "tasp --format json result",
            "description": "The one JSON document every tasp command writes on stdout with "
                           "--format json, on every outcome. Generated by `tasp schema "
                           "--kind result`; do not edit.",
            **schema}


def _union(models: list[type[BaseModel]]) -> Any:
    from functools import reduce
    from operator import or_

    return reduce(or_, models)


def result_schema_text() -> str:
    return json.dumps(result_schema(), indent=2, sort_keys=True) + "\n"
