"""Tampering with a written bundle, for the tests of several folders.

A module of its own (tests/ is on sys.path through the root conftest), as worlds.py is.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tasp_cli.bundle.writer import canonical_json, sha256


def edit_plan(bundle: Path, change: Callable[[dict[str, Any]], Any]) -> None:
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
