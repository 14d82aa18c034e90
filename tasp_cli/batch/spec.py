"""The batch spec: which problems, which seeds, which options, validated like every document.

Why pydantic and the manifest's loader: a spec is a user's file like a problem, so a
typo in it is a located error (``spec.yaml:7:5: error: unknown key 'time_limt' (did you
mean 'time_limit'?)``) before any item runs, and ``tasp schema --kind batch`` gives editors
its JSON Schema. The short form (``tasp batch PROBLEM... --seeds 1-20``) builds the same
model, so both forms expand to items the same way.

Options are layered: the top level's ``plan``, ``simulate`` and ``limits`` apply to
every problem entry; an entry may override single fields of each.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

from pydantic import BeforeValidator, Field, StringConstraints
from pydantic_core import PydanticCustomError

from tasp_cli.errors import Location
from tasp_cli.manifest.common import NonNegative, Positive, RelPath, Strict
from tasp_cli.manifest.yamlio import Document

_RANGE = re.compile(r"^\s*(\d+)\s*(?:-\s*(\d+)\s*)?$")
MAX_SEEDS = 100_000


def parse_seeds(value: Any) -> Any:
    """``"1-20"``, ``"0-4,9"``, an int or a list of ints -> a sorted list without repeats.

    Why a string form: ``--seeds 1-20`` on the command line and ``seeds: 1-20`` in YAML
    say the same thing; ranges are inclusive at both ends, as people read them.
    """
    if isinstance(value, bool):
        return value  # let pydantic refuse it with its own message
    if isinstance(value, int):
        value = [value]
    if isinstance(value, str):
        out: list[int] = []
        for part in value.split(","):
            m = _RANGE.match(part)
            if not m:
                raise PydanticCustomError(
                    "seed_range", "'{part}' is not a seed range: write '1-20', '0-4,9' or "
                    "a list of integers", {"part": part.strip()})
            lo, hi = int(m.group(1)), int(m.group(2) or m.group(1))
            if hi < lo:
                raise PydanticCustomError("seed_range", "seed range '{part}' ends below its "
                                          "start", {"part": part.strip()})
            if hi - lo >= MAX_SEEDS:
                raise PydanticCustomError("seed_range", "seed range '{part}' has more than "
                                          "{n} seeds", {"part": part.strip(), "n": MAX_SEEDS})
            out.extend(range(lo, hi + 1))
        value = out
    if isinstance(value, list) and all(isinstance(v, int) and not isinstance(v, bool)
                                       for v in value):
        return sorted(set(value))
    return value


Seed = Annotated[int, Field(ge=0, le=2**31 - 1)]
SeedRanges = Annotated[str, StringConstraints(pattern=r"^\s*\d+\s*(-\s*\d+\s*)?"
                                              r"(,\s*\d+\s*(-\s*\d+\s*)?)*$")]
Seeds = Annotated[list[Seed], BeforeValidator(parse_seeds, json_schema_input_type=(
    list[Seed] | Seed | SeedRanges)), Field(min_length=1)]


class PlanOptions(Strict):
    """Options of each item's ``tasp plan`` process (the keys of its CLI options)."""

    time_limit: Positive | None = Field(None, description="tasp plan --time-limit (s): "
                                        "the planner's own failsafe, exit 5")
    anytime: bool | None = Field(None, description="tasp plan --anytime")
    learning: bool | None = Field(None, description="false: tasp plan --no-learning")
    storyboard: bool | None = Field(None, description="tasp plan --storyboard")


class SimulateOptions(Strict):
    """Simulate each planned bundle once per ``perturb`` value (seed: the item's)."""

    perturb: list[NonNegative] | None = Field(None, min_length=1, description="tasp "
                                              "simulate --perturb values (m); one run each")
    obs_noise: NonNegative | None = Field(None, description="tasp simulate --obs-noise (m)")
    record: bool | None = Field(None, description="tasp simulate --record into the run "
                                "directory's records/")


class Limits(Strict):
    """How the batch treats each item's processes; not part of an item's key (they do
    not change what a successful item produces)."""

    timeout: Positive | None = Field(None, description="seconds after which the batch "
                                     "kills an item's process (default 600)")
    memory_mib: Annotated[int, Field(ge=64)] | None = Field(
        None, description="address-space limit of each process, MiB (default none)")
    cpus: Positive | None = Field(None, description="CPUs reserved per item on Ray "
                                  "(num_cpus, default 1)")
    retries: Annotated[int, Field(ge=0, le=20)] | None = Field(
        None, description="Ray task retries when a worker or node dies (default 2)")


DEFAULT_TIMEOUT_S = 600.0
DEFAULT_CPUS = 1.0
DEFAULT_RETRIES = 2


class ProblemEntry(Strict):
    """Problems matched by a glob (relative to the spec), with their own overrides."""

    path: RelPath = Field(description="a problem file or a glob such as problems/*.yaml")
    seeds: Seeds | None = None
    plan: PlanOptions | None = None
    simulate: SimulateOptions | None = None
    limits: Limits | None = None


class BatchSpec(Strict):
    """A batch: problems x seeds, each item planned (and simulated) in its own process."""

    tasp: int = Field(description="format version: 1")
    name: str | None = Field(None, max_length=200, description="shown in the summary")
    problems: list[RelPath | ProblemEntry] = Field(min_length=1, description="problem "
                                                  "files or globs, relative to this file")
    seeds: Seeds = Field(default_factory=lambda: [0])
    plan: PlanOptions = Field(default_factory=PlanOptions)
    simulate: SimulateOptions | None = Field(None, description="omit: plan only")
    limits: Limits = Field(default_factory=Limits)

    @property
    def entries(self) -> list[ProblemEntry]:
        """Every entry as a ``ProblemEntry`` (a bare string is a path without overrides)."""
        return [ProblemEntry(path=e) if isinstance(e, str) else e for e in self.problems]


def merged(base: Strict | None, over: Strict | None, cls: type[Strict]) -> Any:
    """Field-by-field override: a field set in ``over`` wins over ``base``."""
    data: dict[str, Any] = {} if base is None else base.model_dump(exclude_none=True)
    if over is not None:
        data.update(over.model_dump(exclude_none=True))
    return cls(**data)


@dataclass(frozen=True)
class LoadedSpec:
    """A validated spec and its source, for errors located in it after validation (a
    glob that matches no file)."""

    spec: BatchSpec
    doc: Document

    @property
    def base(self) -> Path:
        return self.doc.path.resolve().parent

    def where(self, index: int) -> Location:
        return self.doc.location(("problems", index, "path")) if isinstance(
            self.doc.get(("problems", index)), dict) else self.doc.location(("problems", index))


def load_spec(path: Path) -> LoadedSpec:
    """Read and validate a spec file; InputError with located diagnostics otherwise."""
    from tasp_cli.manifest.load import validate_document
    from tasp_cli.manifest.yamlio import load

    doc = load(path)
    return LoadedSpec(validate_document(doc, BatchSpec), doc)


def is_spec(path: Path) -> bool:
    """A spec lists ``problems:``; a problem names its ``manifest:``. Unparsable files
    are left to the loader that reports them."""
    from tasp_cli.manifest.yamlio import load

    try:
        data = load(path).data
    except Exception:
        return False
    return isinstance(data, dict) and "problems" in data and "manifest" not in data


def json_schema_text() -> str:
    """The JSON Schema of batch specs (``tasp schema --kind batch``, docs/batch.schema.json)."""
    import json

    schema = BatchSpec.model_json_schema(ref_template="#/$defs/{model}")
    schema["properties"]["tasp"] = {"const": 1, "description": "format version",
                                    "title": "Tasp"}
    schema = {**schema, "$schema": "https://json-schema.org/draft/2020-12/schema",
              "$id": "https://tasp.invalid/schema/tasp-batch-1.json",
              "title": "tasp batch spec",
              "description": "A tasp batch: problems x seeds, each planned (and simulated) "
                             "in its own process. Generated by `tasp schema --kind batch`; do not "
                             "edit."}
    return json.dumps(schema, indent=2, sort_keys=True) + "\n"
