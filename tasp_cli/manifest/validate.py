"""``tasp validate`` as one library call: every file checked, every finding kept in order.

Why a generator of per-file results: the command prints each file's findings as soon as
that file is checked (a long list of files shows progress), and a manifest shared by
several problems is reported once, at the first file that brings it in.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tasp_cli.errors import Diagnostic, InputError


@dataclass
class FileResult:
    """One file: valid or not, what it is, and the findings not reported before."""

    file: str
    kind: str | None                     # manifest | problem | None when it did not load
    ok: bool
    summary: str
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {"file": self.file, "kind": self.kind, "ok": self.ok, "summary": self.summary}


def validate_files(paths: Iterable[Path]) -> Iterator[FileResult]:
    """Check each file (a problem with its manifest); errors and warnings alike."""
    from tasp_cli.manifest.load import LoadedProblem, load_any

    seen: list[Diagnostic] = []
    for path in paths:
        try:
            loaded = load_any(path)
        except InputError as exc:
            fresh = [d for d in exc.diagnostics if d not in seen]
            seen += fresh
            n = sum(d.severity == "error" for d in fresh)
            yield FileResult(str(path), None, False, f"{n} error(s)", fresh)
            continue
        manifest = getattr(loaded, "manifest", None)
        found = [*(manifest.warnings if manifest is not None else []), *loaded.warnings]
        fresh = [d for d in found if d not in seen]
        seen += fresh
        if isinstance(loaded, LoadedProblem):
            from tasp_cli.manifest.check_places import place_warnings

            fresh += place_warnings(loaded)     # places' nominal base poses (pure Python)
            yield FileResult(str(path), "problem", True,
                             f"problem '{loaded.model.name}' ({len(loaded.model.objects)} "
                             f"objects, manifest {loaded.manifest.path.name})", fresh)
        else:
            yield FileResult(str(path), "manifest", True,
                             f"manifest for robot '{loaded.model.robot.name}' "
                             f"({len(loaded.model.skills)} skills)", fresh)
