"""Helpers for the benchmark-family tests: write a generated instance, load it, plan it
in process (real Fast Downward, OMPL and PyBullet)."""

from __future__ import annotations

import sys
from pathlib import Path
from types import ModuleType

from tasp_cli.manifest.load import LoadedProblem, load_problem
from tasp_cli.refine.atam import Outcome, refine_problem
from tasp_cli.refine.settings import RefineSettings

ROOT = Path(__file__).parents[2]
if str(ROOT) not in sys.path:       # `benchmarks` is a folder of scripts, not installed
    sys.path.insert(0, str(ROOT))


def family(name: str) -> ModuleType:
    import importlib

    return importlib.import_module(f"benchmarks.gen.{name}")


def written(name: str, size: int, folder: Path) -> dict[str, bytes]:
    """Every file one instance writes, by name, as bytes."""
    folder.mkdir(parents=True, exist_ok=True)
    family(name).write(size, folder)
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def load(name: str, size: int, folder: Path) -> LoadedProblem:
    folder.mkdir(parents=True, exist_ok=True)
    return load_problem(family(name).write(size, folder))


def plan(lp: LoadedProblem, seed: int = 0) -> Outcome:
    return refine_problem(lp, RefineSettings(seed=seed))
