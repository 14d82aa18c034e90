"""Helpers for the simulation tests: planning bundles, copying and tampering with them."""

from __future__ import annotations

import shutil
from pathlib import Path

from tasp_cli.refine.run import PlanRequest, run
from tasp_cli.refine.settings import RefineSettings

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "problems"

def plan(problem: Path, out: Path, seed: int = 0) -> Path:
    return run(PlanRequest(problem=problem, out=out, settings=RefineSettings(seed=seed))).bundle


def copy_bundle(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return dst


