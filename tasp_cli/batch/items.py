"""Expand a spec into items (one problem, one seed, its options), each with a content key.

Why a content key: a batch is resumable, and what makes an item "the same item" is
what its result depends on: the bytes of the problem and of every file it reads (the
manifest, URDFs, meshes, trajectories), the options that change what is planned or
simulated, the seed and the tasp version. Paths enter the key relative to the spec (or
the working directory of the short form), so a run directory moved to another machine
with the same checkout at another place still resumes.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tasp_cli import __version__
from tasp_cli.batch.spec import (
    DEFAULT_CPUS,
    DEFAULT_RETRIES,
    DEFAULT_TIMEOUT_S,
    BatchSpec,
    Limits,
    PlanOptions,
    SimulateOptions,
    merged,
)
from tasp_cli.errors import Diagnostic, InputError, Location

_GLOB_CHARS = set("*?[")


@dataclass(frozen=True)
class ItemLimits:
    """An item's resolved limits (every default filled in)."""

    timeout_s: float
    memory_mib: int | None
    cpus: float
    retries: int

    @classmethod
    def of(cls, lim: Limits) -> ItemLimits:
        return cls(timeout_s=lim.timeout or DEFAULT_TIMEOUT_S, memory_mib=lim.memory_mib,
                   cpus=lim.cpus or DEFAULT_CPUS,
                   retries=DEFAULT_RETRIES if lim.retries is None else lim.retries)


@dataclass(frozen=True)
class Item:
    """One unit of work: plan ``problem`` with ``seed``, then simulate per perturbation.

    Plain data (paths, strings, numbers) so that it pickles to a Ray worker unchanged.
    """

    key: str
    problem: str            # absolute path, as the worker opens it
    display: str            # relative to the spec's folder: the table's ``problem``
    seed: int
    plan: dict[str, Any]    # PlanOptions, defaults left out
    simulate: dict[str, Any] | None
    limits: ItemLimits

    @property
    def slug(self) -> str:
        """The item's folder name under the run directory: readable, and unique."""
        return f"{Path(self.display).stem}-seed{self.seed}-{self.key[:10]}"

    @property
    def options_json(self) -> str:
        return canonical({"plan": self.plan, "simulate": self.simulate})

    @property
    def perturbations(self) -> list[float]:
        if self.simulate is None:
            return []
        return list(self.simulate.get("perturb") or [0.0])


#: Called by a backend, in the coordinator's thread, as each item's row comes back.
OnRow = Callable[[Item, dict[str, Any]], None]
#: A backend: run these items with this run directory, reporting each row.
Runner = Callable[[list[Item], Path, OnRow], None]


def canonical(data: Any) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"))


def _matches(base: Path, pattern: str) -> list[Path]:
    full = pattern if os.path.isabs(pattern) else os.path.join(base, pattern)
    if _GLOB_CHARS & set(pattern):
        return [Path(p).resolve() for p in sorted(glob.glob(full, recursive=True))
                if os.path.isfile(p)]
    return [Path(full).resolve()] if os.path.isfile(full) else []


def _display(path: Path, base: Path, pattern: str) -> str:
    """As the user wrote it: relative to ``base`` (the spec's folder, ``..`` included),
    or absolute when the entry is an absolute path or glob."""
    return str(path) if os.path.isabs(pattern) else os.path.relpath(path, base)


def input_digest(problem: Path, base: Path) -> list[tuple[str, str]]:
    """(path relative to ``base``, SHA-256) of the problem and every file it reads.

    A problem that does not load is keyed by its own bytes: its item still runs, and
    the planning process reports the located error as the item's result.
    """
    from tasp_cli.manifest.load import load_problem

    try:
        from tasp_cli.refine.output import input_files

        paths = [p for _, p in input_files(load_problem(problem))]
    except InputError:
        paths = [problem]
    out = []
    for p in paths:
        try:
            digest = hashlib.sha256(p.read_bytes()).hexdigest()
        except OSError:
            digest = "missing"
        out.append((os.path.relpath(p, base), digest))
    return out


def item_key(digest: list[tuple[str, str]], display: str, seed: int,
             options: dict[str, Any]) -> str:
    blob = canonical({"tasp": __version__, "problem": display, "inputs": digest,
                      "seed": seed, "options": options})
    return hashlib.sha256(blob.encode()).hexdigest()


def expand(spec: BatchSpec, base: Path, where: Any = None) -> list[Item]:
    """Every item of ``spec`` in spec order (entries, their matches sorted, seeds).

    ``where(index)`` gives the location of problem entry ``index`` for errors (a glob
    that matches nothing); without it (the short form) errors name the path given.
    """
    items: list[Item] = []
    seen: set[str] = set()
    errors: list[Diagnostic] = []
    digests: dict[Path, list[tuple[str, str]]] = {}
    for i, entry in enumerate(spec.entries):
        found = _matches(base, entry.path)
        if not found:
            what = (f"'{entry.path}' matches no file" if _GLOB_CHARS & set(entry.path)
                    else f"no such file: '{entry.path}'")
            loc = where(i) if where else Location(entry.path)
            errors.append(Diagnostic(loc, "file-not-found", f"{what} (relative to {base})"))
            continue
        plan = merged(spec.plan, entry.plan, PlanOptions).model_dump(exclude_none=True)
        sim = None
        if spec.simulate is not None or entry.simulate is not None:
            sim = merged(spec.simulate, entry.simulate, SimulateOptions).model_dump(
                exclude_none=True)
        limits = ItemLimits.of(merged(spec.limits, entry.limits, Limits))
        options = {"plan": plan, "simulate": sim}
        for problem in found:
            display = _display(problem, base, entry.path)
            if problem not in digests:
                digests[problem] = input_digest(problem, base)
            for seed in entry.seeds or spec.seeds:
                key = item_key(digests[problem], display, seed, options)
                if key in seen:
                    continue
                seen.add(key)
                items.append(Item(key, str(problem), display, seed, plan, sim, limits))
    if errors:
        raise InputError(errors)
    return items
