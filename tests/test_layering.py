"""The package layering of docs/architecture.md, checked on every import in tasp_cli.

Why a test: a one-way dependency graph is what lets refine and simulate evolve apart
(the bundle is their only contract) and keeps `tasp validate` free of the geometric
stack; an import that runs back up is easy to add by accident and costly to undo.
"""

from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "tasp_cli"
#: Top-level modules any package may use (errors, atomic writes, stderr output, the time
#: limit's hard stop).
BASE = {"errors", "atomic", "console", "hardstop", "__init__"}
#: package -> the tasp_cli packages it may import (docs/architecture.md, "Dependency rules").
ALLOWED: dict[str, set[str]] = {
    "cli": {"refine", "simulate", "symbolic", "manifest", "result", "data", "batch", "cli_batch",
            "learn", "export"},
    "export": {"bundle", "manifest", "world"},
    "result": set(),
    "result_models": set(),
    "data": {"manifest", "result_models", "batch"},
    "cli_batch": {"batch"},
    "batch": {"refine", "manifest"},
    "refine": {"bundle", "symbolic", "motion", "world", "manifest"},
    "simulate": {"bundle", "skills", "motion", "world", "manifest", "demos"},
    "learn": {"demos", "world", "manifest"},
    "demos": {"world", "manifest"},
    "skills": {"world", "manifest"},
    "motion": {"world", "manifest"},
    "world": {"manifest"},
    "symbolic": {"manifest"},
    "bundle": set(),
    "manifest": set(),
}


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for name in names:
            parts = name.split(".")
            if parts[0] == "tasp_cli" and len(parts) > 1:
                out.add(parts[1])
    return out


def test_every_import_follows_the_documented_directions() -> None:
    wrong = []
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG).parts
        pkg = rel[0] if len(rel) > 1 else rel[0].removesuffix(".py")
        if pkg in BASE:
            continue
        allowed = ALLOWED.get(pkg)
        assert allowed is not None, f"{pkg}: a new package needs its row in ALLOWED and " \
                                    "in docs/architecture.md"
        for dst in _imports(path) - BASE - {pkg}:
            if dst not in allowed:
                wrong.append(f"{path.relative_to(PKG)} imports tasp_cli.{dst}")
    assert wrong == []
