"""Helpers for the simulation tests: planning bundles, copying and tampering with them."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from tasp_cli.bundle.writer import canonical_json, sha256
from tasp_cli.refine.run import PlanRequest, run
from tasp_cli.refine.settings import RefineSettings

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "problems"

def plan(problem: Path, out: Path, seed: int = 0) -> Path:
    return run(PlanRequest(problem=problem, out=out, settings=RefineSettings(seed=seed))).bundle


def copy_bundle(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return dst


def edit_plan(bundle: Path, change: Any) -> None:
    """Edit plan.json with ``change(plan_dict)`` and re-hash it in bundle.json, so the
    hash check passes and what is checked is the content."""
    plan_path = bundle / "plan.json"
    data = json.loads(plan_path.read_text())
    change(data)
    raw = canonical_json(data)
    plan_path.write_bytes(raw)
    info_path = bundle / "bundle.json"
    info = json.loads(info_path.read_text())
    info["files"]["plan.json"] = sha256(raw)
    info_path.write_bytes(canonical_json(info))
