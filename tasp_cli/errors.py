"""Error types that carry an exit code and, for input errors, source locations.

Why: the CLI has exactly one place that turns a user error into a message and an
exit code (``cli.py``); everything below raises these types and never prints.
Exit codes are part of the public interface (shell pipelines depend on them) and
are documented in ``docs/cli.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any


class ExitCode(IntEnum):
    """Stable process exit codes (docs/cli.md)."""

    OK = 0
    INTERNAL = 1
    INVALID_INPUT = 2
    NO_TASK_PLAN = 3
    REFINEMENT_FAILED = 4
    TIME_LIMIT = 5


@dataclass(frozen=True, order=True)
class Location:
    """A position in a source file; line and column are 1-based, as editors show them."""

    file: str
    line: int = 0
    column: int = 0

    def __str__(self) -> str:
        if self.line <= 0:
            return self.file
        return f"{self.file}:{self.line}:{self.column}"


@dataclass(frozen=True)
class Diagnostic:
    """One problem found in the user's input.

    ``code`` is a stable, machine-readable kind (``unknown-name``, ``schema``...),
    documented in docs/cli.md; ``message`` is for people and may change.
    """

    location: Location | None
    code: str
    message: str
    severity: str = "error"

    def format(self) -> str:
        where = str(self.location) if self.location else "<input>"
        return f"{where}: {self.severity}: {self.message}"

    def to_json(self) -> dict[str, Any]:
        loc = self.location
        return {
            "file": loc.file if loc else None,
            "line": loc.line if loc else None,
            "column": loc.column if loc else None,
            "code": self.code,
            "severity": self.severity,
            "message": self.message,
        }


class TaspError(Exception):
    """Root of every error tasp raises on purpose."""

    exit_code: ExitCode = ExitCode.INTERNAL


class UserError(TaspError):
    """The input or the task is at fault, not tasp: reported without a traceback."""

    exit_code = ExitCode.INVALID_INPUT


@dataclass
class InputError(UserError):
    """Invalid input files: every diagnostic found, not just the first."""

    diagnostics: list[Diagnostic] = field(default_factory=list)

    def __post_init__(self) -> None:
        super().__init__(self.__str__())

    def __str__(self) -> str:
        return "\n".join(d.format() for d in self.diagnostics)


class NoTaskPlanError(UserError):
    """The goal is unreachable at the symbolic level (exit 3)."""

    exit_code = ExitCode.NO_TASK_PLAN


class RefinementError(UserError):
    """Task plans exist but none could be refined geometrically (exit 4)."""

    exit_code = ExitCode.REFINEMENT_FAILED


class TimeLimitError(UserError):
    """The wall-clock failsafe was hit (exit 5)."""

    exit_code = ExitCode.TIME_LIMIT


class InternalError(TaspError):
    """A bug in tasp (exit 1); the CLI shows a traceback under --debug."""

    exit_code = ExitCode.INTERNAL


def did_you_mean(name: str, candidates: Any, *, n: int = 1) -> str:
    """Return ' (did you mean 'x'?)' for the closest candidate, or ''."""
    import difflib

    pool = sorted({str(c) for c in candidates})
    close = difflib.get_close_matches(name, pool, n=n, cutoff=0.6)
    if not close:
        lowered = {c.lower(): c for c in pool}
        if name.lower() in lowered:
            close = [lowered[name.lower()]]
    if not close:
        return ""
    return " (did you mean " + " or ".join(f"'{c}'" for c in close) + "?)"
