"""Error types that carry an exit code and, for input errors, source locations.

Why: the CLI has exactly one place that turns a user error into a message and an
exit code (``cli/run.py``); everything below raises these types and never prints.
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
    """Root of every error tasp raises on purpose.

    ``details`` is the diagnosis for scripts (the failed step, the unreachable goals...),
    written as the ``failure.details`` of ``--format json``; ``kind`` refines the status
    there when one exit code covers several causes. Both are set by the raiser.
    """

    exit_code: ExitCode = ExitCode.INTERNAL
    kind: str = ""
    details: dict[str, Any] = {}  # noqa: RUF012 - replaced per instance, never mutated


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


class UsageError(UserError):
    """A bad option or a missing argument (exit 2), as the command line parser said."""

    kind = "usage"


class NoTaskPlanError(UserError):
    """The goal is unreachable at the symbolic level (exit 3)."""

    exit_code = ExitCode.NO_TASK_PLAN


class RefinementError(UserError):
    """Task plans exist but none could be refined geometrically (exit 4). ``data``:
    the failure and its diagnosis as JSON-ready data (``tasp plan --format json``)."""

    exit_code = ExitCode.REFINEMENT_FAILED
    data: dict[str, Any] | None = None


class TimeLimitError(UserError):
    """The wall-clock failsafe was hit (exit 5)."""

    exit_code = ExitCode.TIME_LIMIT


class InternalError(TaspError):
    """A bug in tasp (exit 1); the CLI shows a traceback under --debug."""

    exit_code = ExitCode.INTERNAL


def edit_distance(a: str, b: str) -> int:
    """Edits (substitution, insertion, deletion, swap of neighbours) from ``a`` to ``b``."""
    prev2: list[int] = []
    prev = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        cur = [i]
        for j, cb in enumerate(b, 1):
            d = min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb))
            if i > 1 and j > 1 and ca == b[j - 2] and a[i - 2] == cb:
                d = min(d, prev2[j - 2] + 1)
            cur.append(d)
        prev2, prev = prev, cur
    return prev[-1]


def ranked(name: str, candidates: Any) -> list[str]:
    """The candidates ``name`` was likely meant to be, best first (ties kept, at most 3).

    Why edit distance with a budget that grows slowly with the length (1 edit up to 8
    characters, 2 up to 12...): a typo is an edit or two ('movabel', 'b2' for 'b1'), while
    a ratio of shared letters pairs unrelated names ('table' and 'movable' share 'able';
    'eraser' and 'drawer' differ by two). Letter case alone is no difference, and a
    short start or ending is one slip ('stowed' for 'stow', 'wipe_start' for 'start').
    """
    pool = sorted({str(c) for c in candidates})
    budget = max(1, (len(name) - 1) // 4)
    low = name.lower()
    scored = sorted((edit_distance(low, c.lower()), c) for c in pool)
    close = [(d, c) for d, c in scored if (d <= budget and d < max(len(c), len(name)))
             or _extends(low, c.lower())]
    if not close:
        return []
    best = close[0][0]
    return [c for d, c in close if d == best][:3]


def _extends(a: str, b: str) -> bool:
    """One name is the other with a short start or ending added: 'stowed' for 'stow',
    'wipe_start' for 'start'."""
    short, long = sorted((a, b), key=len)
    return (len(short) >= 3 and (long.startswith(short) or long.endswith(short))
            and len(long) - len(short) <= max(3, len(short)))


def did_you_mean(name: str, candidates: Any) -> str:
    """Return ' (did you mean 'x'?)' for the closest candidates, or ''."""
    close = ranked(name, candidates)
    if not close:
        return ""
    return " (did you mean " + " or ".join(f"'{c}'" for c in close) + "?)"


def describe_mode(mode: int) -> str:
    """What a file system entry is, in words ('a directory', 'a FIFO (named pipe)'...),
    for messages that say what a path is instead of "not found"."""
    import stat

    kinds = [(stat.S_ISREG, "a regular file"), (stat.S_ISDIR, "a directory"),
             (stat.S_ISLNK, "a symbolic link"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
             (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
             (stat.S_ISSOCK, "a socket")]
    return next((text for test, text in kinds if test(mode)), "not a regular file")
