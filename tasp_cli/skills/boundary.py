"""The boundary around code tasp does not own: skills, classifiers, plugins.

Why: a skill is a black box, possibly a user's or a plugin's, run by ``tasp simulate``.
Whatever it raises, ``SystemExit`` and ``KeyboardInterrupt`` included, is that step's
failure, reported with its traceback, and tasp keeps its own exit codes: a skill must
not be able to end the run with "success" (``sys.exit(0)``) or look like the user's
Ctrl-C. The user's Ctrl-C is told apart by the signal itself: while skill code runs, a
SIGINT handler notes that a signal arrived before raising KeyboardInterrupt, so only
an interrupt that came from a signal is re-raised as the user's.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import traceback
from collections.abc import Callable, Iterator
from typing import Any


class SkillCrash(Exception):
    """Code behind the boundary raised; ``trace`` is its formatted traceback."""

    def __init__(self, entry: str, exc: BaseException) -> None:
        self.entry = entry
        self.kind = type(exc).__name__
        self.detail = str(exc)
        self.trace = "".join(traceback.format_exception(exc))
        detail = f": {self.detail}" if self.detail else ""
        super().__init__(f"{entry} raised {self.kind}{detail}")


@contextlib.contextmanager
def _signal_watch() -> Iterator[dict[str, bool]]:
    """Note whether a SIGINT arrives (main thread only; elsewhere nothing can be told)."""
    seen = {"signal": False}
    if threading.current_thread() is not threading.main_thread():
        yield seen
        return
    previous = signal.getsignal(signal.SIGINT)

    def handler(signum: int, frame: Any) -> None:
        seen["signal"] = True
        if callable(previous):
            previous(signum, frame)
        elif previous != signal.SIG_IGN:
            raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)
    try:
        yield seen
    finally:
        signal.signal(signal.SIGINT, previous)


def guarded(entry: str, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """``fn(*args, **kwargs)``; any exception it raises becomes SkillCrash, except a
    KeyboardInterrupt caused by the user's SIGINT, which stays one."""
    with _signal_watch() as seen:
        try:
            return fn(*args, **kwargs)
        except KeyboardInterrupt as exc:
            if seen["signal"]:
                raise
            raise SkillCrash(entry, exc) from None
        except BaseException as exc:  # SystemExit too: the step's failure, not tasp's exit
            raise SkillCrash(entry, exc) from None

