"""One isolated process: a real crash, a real hang with a grandchild, a stop, a memory cap.

These are the outcomes an item's tasp process can have that tasp itself cannot report;
the batch must classify each and leave nothing running.
"""

from __future__ import annotations

import sys
import threading
import time

import pytest
from batch_helpers import processes_mentioning

from tasp_cli.batch.process import run_process
from tasp_cli.batch.runner import error_of, status_of
from tasp_cli.batch.table import Status


def test_a_segfault_is_a_crashed_row() -> None:
    res = run_process([sys.executable, "-c", "import ctypes; ctypes.string_at(0)"],
                      timeout_s=30)
    assert res.exit_code == -11 and not res.killed
    assert status_of(res) is Status.CRASHED
    assert error_of(res, 30) == "ended by signal 11"


def test_a_hang_is_killed_at_its_timeout_with_its_children() -> None:
    marker = "31.4159"  # a sleep nobody else runs: its grandchild must die too
    t0 = time.perf_counter()
    res = run_process(["sh", "-c", f"sleep {marker} & sleep {marker}; echo never"],
                      timeout_s=0.5)
    assert 0.5 <= time.perf_counter() - t0 < 5
    assert res.killed and status_of(res) is Status.KILLED
    assert error_of(res, 0.5) == "killed by the batch after its 0.5 s timeout"
    assert "never" not in res.stdout
    time.sleep(0.2)
    assert not processes_mentioning(f"sleep {marker}")


def test_stop_ends_a_running_process() -> None:
    stop = threading.Event()
    threading.Timer(0.3, stop.set).start()
    res = run_process(["sleep", "30"], timeout_s=60, stop=stop)
    assert res.stopped and not res.killed and status_of(res) is Status.STOPPED


def test_memory_cap_and_usage() -> None:
    grab = "b = bytearray(400 * 1024 * 1024); print(len(b))"
    capped = run_process([sys.executable, "-c", grab], timeout_s=30, memory_mib=200)
    assert capped.exit_code == 1 and "MemoryError" in capped.stderr
    free = run_process([sys.executable, "-c", grab], timeout_s=30)
    assert free.exit_code == 0 and free.stdout.strip() == str(400 * 1024 * 1024)
    assert free.peak_rss_mib > 400 and free.cpu_s > 0


@pytest.mark.parametrize(("code", "status"), [(0, Status.OK), (2, Status.INVALID_INPUT),
                                              (3, Status.NO_TASK_PLAN),
                                              (4, Status.NO_REFINEMENT),
                                              (5, Status.TIME_LIMIT), (7, Status.CRASHED)])
def test_exit_codes_map_to_statuses(code: int, status: Status) -> None:
    res = run_process([sys.executable, "-c", f"import sys; sys.exit({code})"], timeout_s=30)
    assert status_of(res) is status
