"""Shared by the batch tests: run the CLI, read both tables, compare rows without timings."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pytest

from tasp_cli.cli import _run

REPO = Path(__file__).resolve().parents[2]
KUKA = REPO / "problems" / "bench" / "kuka_cook.yaml"
PACKED = REPO / "problems" / "bench" / "packed_blocks.yaml"

#: Columns that measure the run rather than describe its result.
TIMINGS = ("wall_s", "cpu_s", "peak_rss_mib", "phases_s")


def batch(capsys: pytest.CaptureFixture[str], *args: str | Path
          ) -> tuple[int, dict[str, Any] | None, str]:
    """Run ``tasp batch ARGS --format json`` in this process: (exit, the result document's
    data, stderr)."""
    capsys.readouterr()
    code = _run(["batch", *(str(a) for a in args), "--format", "json"])
    out, err = capsys.readouterr()
    doc = json.loads(out)
    assert doc["command"] == "batch" and doc["exit_code"] == code
    return code, doc["data"], err


def tables(run_dir: Path) -> list[dict[str, Any]]:
    """The rows of results.jsonl, after checking that results.parquet holds the same."""
    import pyarrow.parquet as pq

    rows = [json.loads(line) for line in (run_dir / "results.jsonl").read_text().splitlines()]
    table = pq.read_table(run_dir / "results.parquet").to_pylist()
    for row in table:  # Parquet's map type reads back as (key, value) pairs
        if row["phases_s"] is not None:
            row["phases_s"] = dict(row["phases_s"])
    assert table == rows
    return rows


def without_timings(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for row in rows:
        r = {k: v for k, v in row.items() if k not in TIMINGS}
        if r["simulate"] is not None:
            r["simulate"] = [{k: v for k, v in s.items() if k != "wall_s"}
                             for s in r["simulate"]]
        out.append(r)
    return out


def processes_mentioning(text: str) -> list[str]:
    """Command lines of live processes that mention ``text`` (a run directory)."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            cmd = (Path("/proc") / pid / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if text in cmd and "pytest" not in cmd:
            found.append(cmd)
    return found
