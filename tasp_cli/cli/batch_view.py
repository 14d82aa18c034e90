"""How ``tasp batch`` shows itself on stderr: a progress bar, a line per item, a summary.

Why apart from batching.py: the command stays a thin options-to-request function, and the
library (``tasp_cli/batch``) never imports rich. On a terminal rich draws a live bar
with the item lines above it and a summary table; off a terminal (CI logs, ``2>file``)
every line is plain text, one per item, and the summary is aligned columns.
"""

from __future__ import annotations

import statistics
import sys
from typing import Any

from tasp_cli.batch.items import Item
from tasp_cli.batch.run import BatchReport

SUMMARY_COLUMNS = ("problem", "items", "ok", "failed", "median wall s", "median CPU s",
                   "peak MiB")


def _tty() -> bool:
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty is not None and isatty())


def item_line(done: int, total: int, item: Item, row: dict[str, Any]) -> str:
    what = f"{row['steps']} steps" if row.get("steps") is not None else row.get("error")
    wall = row.get("wall_s")
    took = f", {wall:.1f} s" if wall is not None else ""
    return (f"[{done}/{total}] {row['status']}: {item.display} seed {item.seed} "
            f"({what}{took})")


class BatchProgress:
    """The coordinator's ``Progress``: a rich bar on a terminal, plain lines otherwise."""

    def __init__(self) -> None:
        self._bar: Any = None
        self._task: Any = None
        self.total = self.done = 0

    def __enter__(self) -> BatchProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.stop()

    def start(self, total: int, skipped: int) -> None:
        self.total, self.done = total, skipped
        msg = (f"batch: {total} items, {skipped} already in the table, "
               f"{total - skipped} to run")
        if not _tty():
            sys.stderr.write(msg + "\n")
            sys.stderr.flush()
            return
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._bar = Progress(TextColumn("batch"), BarColumn(), MofNCompleteColumn(),
                             TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn(),
                             console=Console(stderr=True, highlight=False))
        self._bar.start()
        self._bar.console.print(msg, markup=False)
        self._task = self._bar.add_task("batch", total=total, completed=skipped)

    def item_done(self, item: Item, row: dict[str, Any]) -> None:
        self.done += 1
        line = item_line(self.done, self.total, item, row)
        if self._bar is None:
            sys.stderr.write(line + "\n")
            sys.stderr.flush()
            return
        self._bar.console.print(line, markup=False, soft_wrap=True)
        self._bar.advance(self._task)


def _median(values: list[float]) -> float | None:
    return statistics.median(values) if values else None


def per_problem(report: BatchReport) -> list[dict[str, Any]]:
    """One summary record per problem: counts, median wall and CPU time, peak memory."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in report.rows:
        groups.setdefault(r["problem"], []).append(r)
    out = []
    for problem, rows in groups.items():
        failed: dict[str, int] = {}
        for r in rows:
            if r["status"] != "ok":
                failed[r["status"]] = failed.get(r["status"], 0) + 1
        wall = [r["wall_s"] for r in rows if r.get("wall_s") is not None]
        cpu = [r["cpu_s"] for r in rows if r.get("cpu_s") is not None]
        rss = [r["peak_rss_mib"] for r in rows if r.get("peak_rss_mib") is not None]
        out.append({"problem": problem, "items": len(rows),
                    "ok": sum(r["status"] == "ok" for r in rows), "failed": failed,
                    "median_wall_s": _median(wall), "median_cpu_s": _median(cpu),
                    "peak_rss_mib": max(rss) if rss else None})
    return out


def _cells(p: dict[str, Any]) -> list[str]:
    def num(v: float | None, spec: str) -> str:
        return "-" if v is None else format(v, spec)

    failed = ", ".join(f"{n} {k}" for k, n in sorted(p["failed"].items())) or "0"
    return [p["problem"], str(p["items"]), str(p["ok"]), failed,
            num(p["median_wall_s"], ".2f"), num(p["median_cpu_s"], ".2f"),
            num(p["peak_rss_mib"], ".0f")]


def print_summary(report: BatchReport) -> None:
    """The summary table, then where the results are, on stderr."""
    records = [_cells(p) for p in per_problem(report)]
    tail = (f"{len(report.rows)}/{len(report.items)} items in the table, "
            f"{report.counts.get('ok', 0)} ok; ran {report.ran}, skipped {report.skipped}"
            + ("; interrupted (run again to resume)" if report.interrupted else "")
            + f"; results: {report.run_dir / 'results.parquet'} (and .jsonl)")
    if _tty():
        from rich.console import Console
        from rich.table import Table

        table = Table(*SUMMARY_COLUMNS, title="tasp batch")
        for cells in records:
            table.add_row(*cells)
        console = Console(stderr=True, highlight=False)
        console.print(table)
        console.print(tail, markup=False, soft_wrap=True)
        return
    rows = [list(SUMMARY_COLUMNS), *records]
    widths = [max(len(r[i]) for r in rows) for i in range(len(SUMMARY_COLUMNS))]
    for r in rows:
        sys.stderr.write("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True))
                         .rstrip() + "\n")
    sys.stderr.write(tail + "\n")
    sys.stderr.flush()


def report_json(report: BatchReport) -> dict[str, Any]:
    return {"run_dir": str(report.run_dir),
            "results": {"parquet": str(report.run_dir / "results.parquet"),
                        "jsonl": str(report.run_dir / "results.jsonl")},
            "items": len(report.items), "ran": report.ran, "skipped": report.skipped,
            "interrupted": report.interrupted, "counts": report.counts,
            "table_rows": report.table_rows, "problems": per_problem(report)}
