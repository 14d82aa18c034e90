"""The local backend: up to ``jobs`` items at once, each in its own tasp process.

Why threads and not a process pool: the work of an item is already in a child process
(``process.run_process``); a thread only waits for it, so a thread per running item is
all the pool needs, and a stop event reaches every running item at once.
"""

from __future__ import annotations

import threading
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from pathlib import Path
from typing import Any

from tasp_cli.batch.items import Item, OnRow
from tasp_cli.batch.runner import run_item


def run_local(items: list[Item], run_dir: Path, jobs: int, on_row: OnRow) -> None:
    """Run every item; call ``on_row`` in this thread as each finishes.

    On an interrupt (Ctrl-C) the queued items are dropped, the running ones have their
    processes killed (their rows are ``stopped`` and not reported), and the interrupt
    goes on up once every thread has returned.
    """
    stop = threading.Event()
    pool = ThreadPoolExecutor(max_workers=max(1, jobs), thread_name_prefix="tasp-batch")
    futures: dict[Future[dict[str, Any]], Item] = {
        pool.submit(run_item, it, str(run_dir), stop): it for it in items}
    pending = set(futures)
    try:
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                on_row(futures[fut], fut.result())
    except BaseException:
        stop.set()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
