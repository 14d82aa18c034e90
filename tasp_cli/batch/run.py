"""``tasp batch`` as one library call: expand the spec, skip what is done, run the rest
on a backend, keep every finished row, write the table.

Why the coordinator owns the table: workers (threads here, Ray tasks elsewhere) only
return rows, and one process appends them to the journal, so concurrent items never
interleave their writes and a lost worker loses no other item's row.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any, Protocol

from tasp_cli.batch.items import Item, OnRow, Runner, expand
from tasp_cli.batch.spec import BatchSpec
from tasp_cli.batch.table import Journal, Status, finish, read_journal, require_pyarrow


class Backend(StrEnum):
    local = "local"
    ray = "ray"


class Progress(Protocol):
    """What the coordinator tells its caller (the CLI draws a progress bar from it)."""

    def start(self, total: int, skipped: int) -> None: ...

    def item_done(self, item: Item, row: dict[str, Any]) -> None: ...


@dataclass(frozen=True)
class BatchRequest:
    spec: BatchSpec
    base: Path                       # where the spec's relative paths start
    run_dir: Path
    backend: Backend = Backend.local
    jobs: int | None = None          # local: default the number of cores
    address: str | None = None       # ray: None starts a local instance
    retry_failed: bool = False
    where: Callable[[int], Any] | None = None  # location of problem entry i, for errors


@dataclass
class BatchReport:
    run_dir: Path
    items: list[Item]
    rows: list[dict[str, Any]]       # this spec's rows, in table order
    ran: int = 0
    skipped: int = 0
    interrupted: bool = False
    table_rows: int = 0              # the whole table (earlier specs' rows included)
    counts: dict[str, int] = field(default_factory=dict)

    @property
    def all_ok(self) -> bool:
        return len(self.rows) == len(self.items) and all(
            r["status"] == Status.OK for r in self.rows)


def default_jobs() -> int:
    """The cores this process may use (a container's or a taskset's limit included)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def to_run(items: list[Item], done: dict[str, dict[str, Any]], retry_failed: bool
           ) -> list[Item]:
    """Items without a row, and with ``retry_failed`` those whose row is not ``ok``."""
    return [it for it in items if it.key not in done
            or (retry_failed and done[it.key].get("status") != Status.OK)]


def run_batch(req: BatchRequest, progress: Progress | None = None) -> BatchReport:
    """Run the batch; an interrupt keeps every finished row and marks the report."""
    require_pyarrow()
    items = expand(req.spec, req.base, req.where)
    done = read_journal(req.run_dir)
    todo = to_run(items, done, req.retry_failed)
    with contextlib.ExitStack() as stack:
        runner: Runner = _no_items
        if todo and req.backend is Backend.ray:
            from tasp_cli.batch.ray_backend import session

            runner = stack.enter_context(session(req.address, req.jobs))
        elif todo:
            from tasp_cli.batch.local import run_local

            jobs = req.jobs or default_jobs()

            def runner(todo: list[Item], run_dir: Path, on_row: OnRow) -> None:
                run_local(todo, run_dir, jobs, on_row)

        return _run(req, items, done, todo, runner, progress)


def _no_items(todo: list[Item], run_dir: Path, on_row: OnRow) -> None:
    del todo, run_dir, on_row


def _run(req: BatchRequest, items: list[Item], done: dict[str, dict[str, Any]],
         todo: list[Item], runner: Runner, progress: Progress | None) -> BatchReport:
    run_dir = req.run_dir
    report = BatchReport(run_dir, items, [], skipped=len(items) - len(todo))
    if progress is not None:
        progress.start(len(items), report.skipped)
    journal = Journal(run_dir)

    def on_row(item: Item, row: dict[str, Any]) -> None:
        if row["status"] == Status.STOPPED:  # cut short by the interrupt: run it again
            return
        journal.append(row)
        done[item.key] = row
        report.ran += 1
        if progress is not None:
            progress.item_done(item, row)

    try:
        runner(todo, run_dir, on_row)
    except KeyboardInterrupt:
        report.interrupted = True
    finally:
        journal.close()
        table = finish(run_dir, done)
    report.table_rows = len(table)
    keys = {it.key for it in items}
    report.rows = [r for r in table if r["key"] in keys]
    for r in report.rows:
        report.counts[r["status"]] = report.counts.get(r["status"], 0) + 1
    return report
