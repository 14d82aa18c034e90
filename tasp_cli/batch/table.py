"""The results table: one row per item, as JSONL (the journal) and Parquet (the table).

Why two files: ``results.jsonl`` is appended and fsynced as each item finishes, so an
interrupted batch (Ctrl-C, a lost coordinator) keeps every finished row and resumes from
it; ``results.parquet`` is the typed table for pandas, polars or DuckDB, written
atomically at the end of every run (interrupted or not). At the end the journal is
rewritten too, to the same rows: the latest row of every key, sorted by problem, seed
and options, so both files hold one table and a re-run of the same spec gives the same
rows in the same order whatever the backend or the number of workers.
"""

from __future__ import annotations

import contextlib
import json
import os
from enum import StrEnum
from pathlib import Path
from typing import Any

from tasp_cli.atomic import write_bytes_atomic, write_text_atomic

JOURNAL = "results.jsonl"
TABLE = "results.parquet"


class Status(StrEnum):
    """What happened to an item; ``ok`` only when it planned and every simulation
    succeeded. The planner's own outcomes follow tasp's exit codes."""

    OK = "ok"
    SIM_FAILED = "sim_failed"            # planned; a simulation run failed (exit 4)
    INVALID_INPUT = "invalid_input"      # exit 2
    NO_TASK_PLAN = "no_task_plan"        # exit 3
    NO_REFINEMENT = "no_refinement"      # exit 4
    TIME_LIMIT = "time_limit"            # exit 5: the planner's own --time-limit
    INTERNAL_ERROR = "internal_error"    # exit 1: a bug in tasp (or out of memory)
    KILLED = "killed"                    # the batch's timeout killed the process
    CRASHED = "crashed"                  # ended by a signal or an unknown exit code
    STOPPED = "stopped"                  # the batch was interrupted: never recorded


#: Column order of the table, and the Parquet type of each (pyarrow names).
COLUMNS: dict[str, str] = {
    "key": "string", "problem": "string", "problem_name": "string", "seed": "int64",
    "options": "string", "exit_code": "int64", "status": "string", "error": "string",
    "steps": "int64", "task_plans": "int64", "facts": "int64", "phases_s": "phases",
    "wall_s": "float64", "cpu_s": "float64", "peak_rss_mib": "float64",
    "bundle": "string", "bundle_hash": "string", "simulate": "simulate",
    "tasp_version": "string",
}


def sort_key(row: dict[str, Any]) -> tuple[str, int, str]:
    return (row["problem"], row["seed"], row["options"])


def read_journal(run_dir: Path) -> dict[str, dict[str, Any]]:
    """The latest row of every key; a torn last line (a crash mid-write) is dropped."""
    rows: dict[str, dict[str, Any]] = {}
    try:
        text = (run_dir / JOURNAL).read_text()
    except FileNotFoundError:
        return rows
    for line in text.splitlines():
        try:
            row = json.loads(line)
        except ValueError:
            continue
        if isinstance(row, dict) and isinstance(row.get("key"), str):
            rows[row["key"]] = row
    return rows


class Journal:
    """Appends rows to ``results.jsonl``, one fsynced line each."""

    def __init__(self, run_dir: Path) -> None:
        run_dir.mkdir(parents=True, exist_ok=True)
        self._fh = (run_dir / JOURNAL).open("a", encoding="utf-8")

    def append(self, row: dict[str, Any]) -> None:
        self._fh.write(json.dumps(row, sort_keys=True) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        with contextlib.suppress(OSError):
            self._fh.close()


def finish(run_dir: Path, rows: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """Write both files from ``rows`` (every key's latest row), sorted; return them."""
    ordered = sorted(rows.values(), key=sort_key)
    write_bytes_atomic(run_dir / TABLE, parquet_bytes(ordered))
    write_text_atomic(run_dir / JOURNAL,
                      "".join(json.dumps(r, sort_keys=True) + "\n" for r in ordered))
    return ordered


def arrow_schema() -> Any:
    import pyarrow as pa

    simulate = pa.list_(pa.struct([
        ("perturb", pa.float64()), ("exit_code", pa.int64()), ("status", pa.string()),
        ("failed_step", pa.int64()), ("message", pa.string()), ("wall_s", pa.float64())]))
    special = {"phases": pa.map_(pa.string(), pa.float64()), "simulate": simulate}
    return pa.schema([(name, special.get(kind) or getattr(pa, kind)())
                      for name, kind in COLUMNS.items()])


def parquet_bytes(rows: list[dict[str, Any]]) -> bytes:
    """The rows as one Parquet file, with a fixed schema (so an all-null column keeps
    its type, and tables of two runs concatenate)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist([{c: r.get(c) for c in COLUMNS} for r in rows],
                                 schema=arrow_schema())
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()


def require_pyarrow() -> None:
    """Fail before any item runs, not after an hour of planning."""
    try:
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        from tasp_cli.errors import UserError

        raise UserError("tasp batch writes its results table as Parquet with pyarrow, "
                        "which is not installed: pip install 'tasp[batch]'") from None
