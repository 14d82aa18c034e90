"""The package layering of docs/architecture.md, checked on every import in tasp_cli.

Why a test: a one-way dependency graph is what lets refine and simulate evolve apart
(the bundle is their only contract) and keeps `tasp validate` free of the geometric
stack; an import that runs back up is easy to add by accident and costly to undo. The
same holds for PyBullet: world/ is its only user, so the physics engine can be read (and
replaced) in one package.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "tasp_cli"
#: Top-level modules any package may use (errors, atomic writes, stderr output, the time
#: limit's hard stop).
BASE = {"errors", "atomic", "console", "hardstop", "__init__"}
#: package -> the tasp_cli packages it may import (docs/architecture.md, "Dependency rules").
ALLOWED: dict[str, set[str]] = {
    "entry": {"cli"},
    "cli": {"refine", "simulate", "manifest", "result", "data", "batch",
            "learn", "view", "export"},
    "export": {"bundle", "manifest", "world"},
    "result": set(),
    "result_models": set(),
    "data": {"manifest", "result_models", "batch"},
    "batch": {"refine", "manifest"},
    "refine": {"bundle", "symbolic", "motion", "world", "manifest"},
    "simulate": {"bundle", "skills", "motion", "world", "manifest", "demos"},
    "learn": {"demos", "world", "manifest"},
    "view": {"bundle", "refine", "world", "manifest"},
    "demos": {"world", "manifest"},
    "skills": {"world", "manifest"},
    "motion": {"world", "manifest"},
    "world": {"manifest"},
    "symbolic": {"manifest"},
    "bundle": set(),
    "manifest": set(),
}


def _imported(path: Path) -> Iterator[str]:
    """Every absolute module name a file imports."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)


def _imports(path: Path) -> set[str]:
    """The tasp_cli packages a file imports."""
    return {parts[1] for parts in (n.split(".") for n in _imported(path))
            if parts[0] == "tasp_cli" and len(parts) > 1}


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


#: Modules outside world/ that still import PyBullet, each pending its move behind world/'s
#: methods (docs/architecture.md, "Dependency rules"). Only shrinks.
PYBULLET_PENDING: set[str] = set()


def _pybullet_imports(path: Path) -> list[str]:
    """PyBullet (or world's private handle on it, ``world._pb``) imported by a module."""
    return [n for n in _imported(path) if n.split(".")[0] in ("pybullet", "pybullet_data")
            or n == "tasp_cli.world._pb"]


def test_only_world_imports_pybullet() -> None:
    wrong = []
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG)
        if rel.parts[0] == "world" or rel.as_posix() in PYBULLET_PENDING:
            continue
        wrong += [f"{rel} imports {name}" for name in _pybullet_imports(path)]
    assert wrong == []


def test_the_pending_pybullet_allowance_is_still_needed() -> None:
    stale = [m for m in sorted(PYBULLET_PENDING) if not _pybullet_imports(PKG / m)]
    assert stale == [], f"{stale} no longer import PyBullet: drop them from PYBULLET_PENDING"
