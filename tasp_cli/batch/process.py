"""Run one tasp process as an isolated unit: its own session, a kill deadline, its usage.

Why a process per item (not a function call in a worker): a crash in a C extension
(PyBullet, OMPL), a hang in a planner or memory running away kills that process only;
the batch records the outcome and goes on. Why its own session: the item's whole tree
(Fast Downward's translator and search are grandchildren) is killed together, and a
Ctrl-C at the terminal reaches the batch, which then stops its items on purpose.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class ProcessResult:
    """What one process did: exit (negative: the signal that ended it), output, usage."""

    exit_code: int
    stdout: str
    stderr: str
    wall_s: float
    cpu_s: float            # user + system, the process and the children it waited for
    peak_rss_mib: float     # largest resident set among them (ru_maxrss)
    killed: bool            # by the deadline
    stopped: bool = False   # by the batch stopping (Ctrl-C, cancellation)


def _prctl() -> Any:
    """libc's prctl on Linux, looked up before any fork (a child must only call it)."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None


_PRCTL = _prctl()
_PR_SET_PDEATHSIG = 1


def _child_setup(memory_mib: int | None) -> Callable[[], None]:
    """What the child does between fork and exec: only system calls.

    The parent-death signal: when the thread waiting for the item dies (a Ray worker
    killed by its node, the batch killed with SIGKILL), the item's process is killed
    too instead of running on unwatched.
    """
    cap = None if memory_mib is None else memory_mib * 1024 * 1024

    def setup() -> None:
        if _PRCTL is not None:
            _PRCTL(_PR_SET_PDEATHSIG, signal.SIGKILL)
        if cap is not None:
            resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    return setup


def run_process(cmd: list[str], *, timeout_s: float, memory_mib: int | None = None,
                stop: threading.Event | None = None, cwd: str | os.PathLike[str] | None = None
                ) -> ProcessResult:
    """Run ``cmd`` to its end, its deadline, or ``stop``; never raise for its outcome.

    ``os.wait4`` gives the usage of the child including the descendants it waited for
    (Fast Downward's processes), which ``resource.getrusage`` cannot attribute to one
    item when several run at once. Polling every 10 ms costs nothing next to a
    planning process of a second or more.
    """
    t0 = time.perf_counter()
    with tempfile.TemporaryFile() as out_f, tempfile.TemporaryFile() as err_f:
        proc = subprocess.Popen(cmd, stdout=out_f, stderr=err_f, stdin=subprocess.DEVNULL,
                                start_new_session=True, cwd=cwd,
                                preexec_fn=_child_setup(memory_mib))
        killed = stopped = False
        try:
            while True:
                pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
                if pid:
                    break
                if time.perf_counter() - t0 > timeout_s:
                    killed = True
                elif stop is not None and stop.is_set():
                    stopped = True
                if killed or stopped:
                    _kill_group(proc.pid)
                    pid, status, usage = os.wait4(proc.pid, 0)
                    break
                time.sleep(0.01)
        except BaseException:  # an interrupt or a Ray cancellation: leave no process behind
            _kill_group(proc.pid)
            with contextlib.suppress(ChildProcessError):
                os.wait4(proc.pid, 0)
            raise
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)  # Popen must not reap it again
        _kill_group(proc.pid)  # a grandchild left running by a crashed parent
        out_f.seek(0)
        err_f.seek(0)
        return ProcessResult(
            exit_code=proc.returncode, stdout=out_f.read().decode(errors="replace"),
            stderr=err_f.read().decode(errors="replace"), wall_s=wall,
            cpu_s=usage.ru_utime + usage.ru_stime, peak_rss_mib=usage.ru_maxrss / 1024,
            killed=killed, stopped=stopped)


def _kill_group(pgid: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(pgid, signal.SIGKILL)
