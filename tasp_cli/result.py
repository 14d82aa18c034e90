"""The one JSON document every command writes with ``--format json``, on every outcome.

Why one envelope: a script runs ``tasp X --format json | jq .status`` and gates on
``exit_code`` whatever X is and however it ended (success, invalid input, no task plan,
no refinement, time limit, even a bug), and reads the command's own data from ``data``.
The envelope is written here as plain dicts (no pydantic on the hot path of a 100 ms
command); its shape is stated once, as the pydantic models of ``result_models.py``, from
which ``tasp schema --kind result`` is generated, and the tests validate every command's
output against that schema.

A command builds a ``Reply`` (command name, json or not), fills in ``data``,
``diagnostics`` and ``message`` as it learns them, and either returns or raises; the
CLI's single error handler calls ``Reply.finish`` with the exit code and the exception.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from tasp_cli.errors import Diagnostic, ExitCode, InputError, TaspError

#: Version of the envelope's shape; bumped only when a key changes meaning or goes away.
RESULT_VERSION = 1

#: ``status`` is the name of the exit code, so ``status`` and ``exit_code`` never disagree.
STATUS: dict[int, str] = {
    int(ExitCode.OK): "ok",
    int(ExitCode.INTERNAL): "internal_error",
    int(ExitCode.INVALID_INPUT): "invalid_input",
    int(ExitCode.NO_TASK_PLAN): "no_task_plan",
    int(ExitCode.REFINEMENT_FAILED): "refinement_failed",
    int(ExitCode.TIME_LIMIT): "time_limit",
    130: "interrupted",
}


def status_for(code: int) -> str:
    return STATUS.get(code, "internal_error")


@dataclass
class Reply:
    """What one command invocation will report: filled in as the command runs."""

    command: str
    json: bool
    data: dict[str, Any] | None = None
    diagnostics: list[Diagnostic] = field(default_factory=list)
    message: str = ""
    written: bool = False

    def document(self, code: int, exc: BaseException | None = None) -> dict[str, Any]:
        """The envelope for exit ``code`` (``exc`` is what ended the command, if anything)."""
        diagnostics = list(self.diagnostics)
        failure: dict[str, Any] | None = None
        message = self.message
        if isinstance(exc, InputError):
            diagnostics.extend(d for d in exc.diagnostics if d not in diagnostics)
        if code != 0:
            failure = failure_of(code, exc)
            if isinstance(exc, InputError):
                n = len([d for d in diagnostics if d.severity == "error"])
                failure["message"] = f"{n} error{'s' if n != 1 else ''} found"
            message = failure["message"] or message
        return {"result": RESULT_VERSION, "command": self.command, "status": status_for(code),
                "exit_code": code, "message": message,
                "diagnostics": [d.to_json() for d in diagnostics],
                "failure": failure, "data": self.data}

    def finish(self, code: int, exc: BaseException | None = None) -> None:
        """Write the envelope once (json mode only); later calls do nothing."""
        if not self.json or self.written:
            return
        self.written = True
        sys.stdout.write(json.dumps(self.document(code, exc), indent=2) + "\n")
        sys.stdout.flush()


def failure_of(code: int, exc: BaseException | None) -> dict[str, Any]:
    """The failure diagnosis: a kind scripts can switch on, a message, typed details."""
    kind = status_for(code)
    details: dict[str, Any] = {}
    if isinstance(exc, TaspError):
        details = dict(getattr(exc, "details", None) or {})
        kind = getattr(exc, "kind", None) or kind
    if exc is None:
        message = kind.replace("_", " ")
    elif isinstance(exc, TaspError) or code != int(ExitCode.INTERNAL):
        message = str(exc)
    else:
        message = f"internal error (a bug in tasp): {type(exc).__name__}: {exc}"
    return {"kind": kind, "message": message, "details": details}


def reply_from_argv(argv: Sequence[str], commands: Sequence[str]) -> Reply:
    """A Reply for an invocation that failed before its command ran (a usage error).

    Why read argv: a bad option is refused before the command's code runs, yet a script
    that asked for ``--format json`` still gets its one document.
    """
    args = list(argv)
    command = next((a for a in args if a in commands), "")
    wants = any(a == "--format=json" or (a == "--format" and i + 1 < len(args)
                                          and args[i + 1] == "json")
                for i, a in enumerate(args))
    return Reply(command=command, json=wants)
