"""``tasp batch``: many problems and seeds, each item in its own process."""

from __future__ import annotations

import contextlib
import signal
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer

from tasp_cli.cli.app import Format, app, reply
from tasp_cli.cli.options import FormatOpt
from tasp_cli.errors import ExitCode


class BatchBackend(StrEnum):
    """tasp_cli.batch.run.Backend's values, here so that every other command starts
    without importing the batch package (typer needs the choices at definition)."""

    local = "local"
    ray = "ray"


_Out = Annotated[Path | None, typer.Option(
    "-o", "--out", help="Run directory: bundles, logs and the results table (default: "
    "out/<spec stem>, or out/batch).")]
_Seeds = Annotated[str | None, typer.Option(
    "--seeds", help="Short form: seeds, e.g. 1-20 or 0-4,9 (default 0).")]
_TimeLimit = Annotated[float | None, typer.Option(
    "--time-limit", min=0.0, help="Short form: tasp plan --time-limit.")]
_Perturb = Annotated[list[float] | None, typer.Option(
    "--perturb", min=0.0, metavar="SIGMA", help="Short form: simulate each bundle with this "
    "perturbation (repeatable).")]
_Record = Annotated[bool, typer.Option("--record", help="Short form: record each "
                                       "simulation.")]
_Timeout = Annotated[float | None, typer.Option(
    "--timeout", min=0.0, help="Short form: kill an item's process after this many seconds "
    "(default 600).")]
_Memory = Annotated[int | None, typer.Option(
    "--memory", metavar="MIB", help="Short form: address-space limit per process.")]
_Jobs = Annotated[int | None, typer.Option(
    "--jobs", "-j", min=1, help="Items at once (default: the number of cores).")]
_Backend = Annotated[BatchBackend, typer.Option("--backend", help="local (a process pool) "
                                                "or ray.")]
_Address = Annotated[str | None, typer.Option(
    "--address", help="Ray: auto or ray://HOST:PORT (default: a new local instance).")]
_RetryFailed = Annotated[bool, typer.Option("--retry-failed", help="Run again the items "
                                            "whose row is not ok.")]


@app.command()
def batch(
    inputs: Annotated[list[Path], typer.Argument(help="A batch spec (YAML), or problem "
                                                 "files (the short form).")],
    out: _Out = None,
    seeds: _Seeds = None,
    time_limit: _TimeLimit = None,
    perturb: _Perturb = None,
    record: _Record = False,
    timeout: _Timeout = None,
    memory: _Memory = None,
    jobs: _Jobs = None,
    backend: _Backend = BatchBackend.local,
    address: _Address = None,
    retry_failed: _RetryFailed = False,
    fmt: FormatOpt = Format.text,
) -> None:
    """Plan (and simulate) many problems and seeds, each item in its own process.

    Items already in RUN_DIR's table are skipped (their key hashes the problem's files,
    the options, the seed and the tasp version); --retry-failed runs the failed ones
    again. Writes RUN_DIR/results.parquet and results.jsonl; progress and a summary go
    to stderr, and --format json prints the summary on stdout. Exit 0 when every item is
    ok, 4 when some are not (the table says why), 2 for an invalid spec, 130 on Ctrl-C
    or SIGTERM (finished rows are kept; run again to resume).

    Example: tasp batch problems/bench/kuka_cook.yaml --seeds 1-20 -o out/kuka

    Example: tasp batch nightly.yaml -o /shared/runs/nightly --backend ray --address auto
    """
    from tasp_cli.batch.run import Backend, BatchRequest
    from tasp_cli.batch.shortform import resolve
    from tasp_cli.cli.batch_view import print_summary, report_json

    rep = reply("batch", fmt)
    options = {"seeds": seeds, "time_limit": time_limit, "perturb": perturb,
               "record": record, "timeout": timeout, "memory_mib": memory}
    spec, base, loaded = resolve(inputs, options)
    run_dir = out or Path("out") / (inputs[0].stem if loaded else "batch")
    report = _run_interruptible(BatchRequest(spec, base, run_dir, Backend(backend.value),
                                             jobs, address, retry_failed,
                                             loaded.where if loaded else None))
    print_summary(report)
    rep.data = report_json(report)
    rep.message = f"batch: {report.ran} item(s) run, {report.skipped} skipped"
    if report.interrupted:
        raise typer.Exit(130)
    if not report.all_ok:
        raise typer.Exit(int(ExitCode.REFINEMENT_FAILED))


def _run_interruptible(req: Any) -> Any:
    """Run the batch with SIGTERM (a CI job cancelled, a pod evicted) stopping it as
    Ctrl-C does: the running items are killed, the finished rows kept, the table
    written."""
    from tasp_cli.batch.run import run_batch
    from tasp_cli.cli.batch_view import BatchProgress

    previous = None
    with contextlib.suppress(ValueError):  # not the main thread: a library caller's choice
        previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        with BatchProgress() as progress:
            return run_batch(req, progress)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _interrupt(signum: int, frame: Any) -> None:
    del signum, frame
    raise KeyboardInterrupt
