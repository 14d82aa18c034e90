"""The time limit as a hard stop for the whole process, start-up included.

Why a watchdog: ``--time-limit`` is checked cooperatively between the pieces of work
(task searches, step refinements), but some pieces cannot be interrupted from Python
(an import, a world build, one motion-planner call), and on a loaded machine start-up
alone can take a second. So ``tasp``'s console entry point arms a watchdog thread that,
``GRACE`` seconds after the limit (counted from the process's own start time, read from
/proc), kills the planner subprocesses tasp started, removes their scratch folders,
says so and exits 5 immediately. It never fires inside a critical section (the bundle
being written and swapped in: milliseconds), and once the bundle is written it is
disarmed: a run that succeeded is not turned into a failure while it prints its summary.
Library callers (tests, benchmarks calling ``run``) never arm it.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import sys
import threading
import time
from collections.abc import Iterator

#: Seconds past the limit at which the watchdog stops the process.
GRACE = 0.15

_lock = threading.RLock()
_children: set[int] = set()
_scratch: set[str] = set()
_state: dict[str, object] = {"armed": False}
_IMPORTED = time.perf_counter()


def process_start() -> float:
    """The process's start as a ``time.perf_counter()`` value (Linux: from /proc; else
    the import of this module, a few tens of milliseconds later)."""
    try:
        with open("/proc/self/stat", "rb") as fh:
            fields = fh.read().rsplit(b")", 1)[1].split()
        with open("/proc/uptime", "rb") as fh:
            uptime = float(fh.read().split()[0])
        started = int(fields[19]) / os.sysconf("SC_CLK_TCK")   # field 22: starttime
        return time.perf_counter() - max(0.0, uptime - started)
    except (OSError, ValueError, IndexError):
        return _IMPORTED


def arm(limit: float, start: float | None = None) -> None:
    """Stop the process (exit 5) ``limit + GRACE`` seconds after ``start``."""
    begin = process_start() if start is None else start
    _state["armed"] = True

    def watch() -> None:
        while True:
            left = begin + limit + GRACE - time.perf_counter()
            if left <= 0:
                break
            time.sleep(min(left, 0.05))
        with _lock:                       # waits for a bundle being written
            if not _state["armed"]:
                return
            _stop(limit, time.perf_counter() - begin)

    threading.Thread(target=watch, name="tasp-time-limit", daemon=True).start()


def disarm() -> None:
    with _lock:
        _state["armed"] = False


def _stop(limit: float, elapsed: float) -> None:
    for pgid in list(_children):
        with contextlib.suppress(OSError):
            os.killpg(pgid, signal.SIGKILL)
    for path in list(_scratch):
        shutil.rmtree(path, ignore_errors=True)
    with contextlib.suppress(OSError, ValueError):
        if sys.stderr.isatty():   # the progress spinner hid the cursor: show it again
            sys.stderr.write("\r\x1b[2K\x1b[?25h")
        sys.stderr.write(f"error: time limit of {limit:g} s reached (stopped after "
                         f"{elapsed:.2f} s)\n")
        sys.stderr.flush()
        sys.stdout.flush()
    os._exit(5)


@contextlib.contextmanager
def critical() -> Iterator[None]:
    """A section the watchdog waits for (writing and swapping in the bundle)."""
    with _lock:
        yield


@contextlib.contextmanager
def child(pgid: int) -> Iterator[None]:
    """A subprocess group the watchdog kills if it fires."""
    _children.add(pgid)
    try:
        yield
    finally:
        _children.discard(pgid)


@contextlib.contextmanager
def scratch(path: str) -> Iterator[None]:
    """A temporary folder the watchdog removes if it fires."""
    _scratch.add(path)
    try:
        yield
    finally:
        _scratch.discard(path)


def limit_from_argv(argv: list[str]) -> float | None:
    """``--time-limit S`` of a ``plan`` command, read before typer parses it (the
    watchdog must start first); a malformed value is left for typer to report."""
    if "plan" not in argv:
        return None
    for i, arg in enumerate(argv):
        value = argv[i + 1] if arg == "--time-limit" and i + 1 < len(argv) else (
            arg.split("=", 1)[1] if arg.startswith("--time-limit=") else None)
        if value is not None:
            try:
                limit = float(value)
            except ValueError:
                return None
            return limit if limit == limit and limit != float("inf") else None
    return None
