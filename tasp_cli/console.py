"""Where the CLI's human-facing messages go: stderr, plainly unless a person watches.

Why not always rich: importing `rich.console` costs ~30 ms, a twentieth of
`tasp validate`'s budget, and in a pipeline (stderr not a terminal) rich renders
nothing a plain write would not: no spinner, no colour. So a terminal gets rich's
console (the live "planning..." status line); anything else gets `PlainConsole`,
which writes each message as one unwrapped line, as CI logs and `grep` want.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


class _Status:
    """A status line that is not shown (nobody watches a pipe)."""

    def update(self, message: str) -> None:
        del message


class PlainConsole:
    """The subset of rich's Console the CLI uses, writing plain lines to stderr."""

    def print(self, text: Any = "", *, markup: bool = False) -> None:
        del markup  # messages are never markup: paths may contain '['
        sys.stderr.write(f"{text}\n")
        sys.stderr.flush()

    @contextmanager
    def status(self, message: str) -> Iterator[_Status]:
        del message
        yield _Status()


def stderr_console() -> Any:
    """rich's console on a terminal, PlainConsole otherwise."""
    isatty = getattr(sys.stderr, "isatty", None)
    if isatty is not None and isatty():
        from rich.console import Console

        return Console(stderr=True, highlight=False, soft_wrap=True)
    return PlainConsole()
