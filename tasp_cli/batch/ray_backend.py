"""The Ray backend: one Ray task per item, on a cluster or a local Ray instance.

Ray does the scheduling: each task asks for ``num_cpus`` (the spec's ``limits.cpus``),
is retried by Ray when its worker or node dies (``max_retries``: ``limits.retries``),
and returns its row through the object store; the coordinator only writes the table.
An item's own failure (exit 3, a crash of its tasp process, its timeout) is a row, not
a task failure, so Ray never retries it. Ctrl-C cancels the tasks still queued or
running: a running task receives KeyboardInterrupt, and ``process.run_process`` kills
the item's tasp process before the task ends.

Every worker needs tasp installed (``pip install 'tasp[ray]'``, the same version as the
coordinator) and the same paths: the problems and the run directory on a file system
all nodes share.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from tasp_cli.batch.items import Item, OnRow, Runner
from tasp_cli.batch.runner import base_row
from tasp_cli.batch.table import Status
from tasp_cli.errors import UserError


def import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise UserError("--backend ray needs Ray, which is not installed: "
                        "pip install 'tasp[ray]'") from None
    return ray


def _task(item: Item, run_dir: str) -> dict[str, Any]:
    from tasp_cli.batch.runner import run_item

    return run_item(item, run_dir)


def connect(ray: Any, address: str | None, jobs: int | None) -> bool:
    """Join ``address`` (``auto``, ``ray://host:port``) or start a local instance;
    True when this call started Ray (so the batch shuts it down again)."""
    if ray.is_initialized():
        return False
    kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                              "logging_level": "ERROR"}
    if address is None and jobs is not None:
        kwargs["num_cpus"] = jobs
    try:
        ray.init(address=address, **kwargs)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise UserError(f"cannot connect to Ray at '{address}': {exc}") from None
    return True


@contextmanager
def session(address: str | None, jobs: int | None) -> Iterator[Runner]:
    """Connect (or start a local instance) first, so that an unreachable cluster is said
    before anything is written; shut down on leaving only what this call started."""
    ray = import_ray()
    started = connect(ray, address, jobs)
    try:
        yield lambda items, run_dir, on_row: run_tasks(ray, items, run_dir, on_row)
    finally:
        if started:
            ray.shutdown()


def run_tasks(ray: Any, items: list[Item], run_dir: Path, on_row: OnRow) -> None:
    """Run every item as a Ray task; call ``on_row`` here as each row comes back."""
    remote = ray.remote(_task)
    refs = {remote.options(num_cpus=it.limits.cpus, max_retries=it.limits.retries,
                           retry_exceptions=False, name=f"tasp-batch:{it.slug}")
            .remote(it, str(run_dir.resolve())): it for it in items}
    pending = list(refs)
    try:
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                on_row(refs[ref], _row(ray, ref, refs[ref]))
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=False, recursive=True)
        raise


def _row(ray: Any, ref: Any, item: Item) -> dict[str, Any]:
    """The task's row, or a ``crashed`` row when Ray gave up on the task (its worker
    died more often than ``retries`` allowed)."""
    try:
        return ray.get(ref)
    except ray.exceptions.RayError as exc:
        row = base_row(item)
        lines = [ln for ln in str(exc).splitlines() if ln.strip()]
        row.update(status=str(Status.CRASHED), error=f"Ray task failed: "
                   f"{lines[0] if lines else type(exc).__name__}"[:2000])
        return row
