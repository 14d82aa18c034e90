"""Read and write demonstration files: JSON Lines (``.jsonl``) or Parquet (``.parquet``).

JSONL needs nothing beyond the standard library and is what ``tasp simulate
--record-demos`` writes by default; Parquet needs pyarrow (``pip install
'tasp[parquet]'``), imported only when a Parquet file is read or written. A bad record
is reported at its file and line (JSONL) or row (Parquet), every bad record at once.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from tasp_cli.atomic import write_bytes_atomic, write_text_atomic
from tasp_cli.demos.format import Demonstration
from tasp_cli.errors import Diagnostic, InputError, Location, UserError

SUFFIXES = (".jsonl", ".parquet")
#: a LeRobot mapping file (demos/lerobot.py): read, never written
MAPPINGS = (".yaml", ".yml")


def _kind(path: Path, reading: bool = False) -> str:
    suffix = path.suffix.lower()
    known = SUFFIXES + (MAPPINGS if reading else ())
    if suffix not in known:
        verb = "read from" if reading else "written to"
        raise InputError([Diagnostic(Location(str(path)), "demo-format",
                                     f"demonstrations are {verb} {', '.join(known)} files, "
                                     f"not '{suffix or path.name}'")])
    return "mapping" if suffix in MAPPINGS else suffix[1:]


def check_demo_path(path: str | Path) -> None:
    """A file demonstrations can be written to: a known suffix (and pyarrow for Parquet)."""
    if _kind(Path(path)) == "parquet":
        pyarrow_modules()


def pyarrow_modules() -> tuple[Any, Any]:
    """pyarrow and pyarrow.parquet, or a clear message naming the extra."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise UserError("Parquet needs pyarrow: pip install 'tasp[parquet]' (or write "
                        ".jsonl instead)") from None
    return pa, pq


def _errors(path: Path, where: int, exc: ValidationError, row: bool) -> list[Diagnostic]:
    out = []
    for e in exc.errors():
        loc = ".".join(str(p) for p in e["loc"]) or "record"
        label = f"row {where}: " if row else ""
        out.append(Diagnostic(Location(str(path), 0 if row else where, 1), "demo-schema",
                              f"{label}{loc}: {e['msg']}"))
    return out


def validate_records(path: Path, rows: Iterable[tuple[int, Any]], row: bool = False
                     ) -> list[Demonstration]:
    """Records (with their line or row numbers) as Demonstrations; all errors at once."""
    out: list[Demonstration] = []
    diags: list[Diagnostic] = []
    for where, data in rows:
        try:
            out.append(Demonstration.model_validate(data))
        except ValidationError as exc:
            diags.extend(_errors(path, where, exc, row))
    if diags:
        raise InputError(diags[:50])
    return out


def _read_jsonl(path: Path) -> list[Demonstration]:
    lines = [(n, line) for n, line in enumerate(
        path.read_text(encoding="utf-8").splitlines(), start=1) if line.strip()]
    try:   # pydantic's own JSON parser, about twice as fast on a run's large sweeps
        return [Demonstration.model_validate_json(line) for _, line in lines]
    except ValidationError:
        pass   # read again below, to say every bad line as a JSON or a schema error
    rows: list[tuple[int, Any]] = []
    diags: list[Diagnostic] = []
    for n, line in lines:
        try:
            rows.append((n, json.loads(line)))
        except json.JSONDecodeError as exc:
            diags.append(Diagnostic(Location(str(path), n, exc.colno), "demo-json",
                                    f"not a JSON record: {exc.msg}"))
    if diags:
        raise InputError(diags[:50])
    return validate_records(path, rows)


def _prune(value: Any) -> Any:
    """Parquet structs carry every field of every row; a field a row did not have
    comes back as None and is dropped, so the strict model sees what was written."""
    if isinstance(value, dict):
        return {k: _prune(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [_prune(v) for v in value]
    return value


def _read_parquet(path: Path) -> list[Demonstration]:
    _, pq = pyarrow_modules()
    try:
        table = pq.read_table(path)
    except Exception as exc:  # pyarrow raises its own error types for a bad file
        raise InputError([Diagnostic(Location(str(path)), "demo-parquet",
                                     f"not a readable Parquet file: {exc}")]) from None
    return validate_records(path, ((i, _prune(r)) for i, r in enumerate(table.to_pylist())),
                            row=True)


def read_demos(path: str | Path) -> list[Demonstration]:
    """Every demonstration in one file (or described by a LeRobot mapping file)."""
    p = Path(path)
    kind = _kind(p, reading=True)
    if not p.is_file():
        raise InputError([Diagnostic(Location(str(p)), "file-not-found",
                                     "no such demonstration file")])
    if kind == "mapping":
        from tasp_cli.demos.lerobot import read_lerobot

        return read_lerobot(p)
    return _read_jsonl(p) if kind == "jsonl" else _read_parquet(p)


def write_demos(path: str | Path, demos: Sequence[Demonstration], *, append: bool = True
                ) -> int:
    """Write demonstrations (after those already in the file when ``append``). Returns how
    many the file holds.

    A new file, a rewrite and every Parquet write go through a temporary file and a
    rename: an interrupted run leaves the old file whole. Appending to JSONL adds the new
    lines only (:func:`_append_jsonl`), without reading the old records back: a
    recording of N runs appended run by run would otherwise parse O(N^2) records."""
    p = Path(path)
    kind = _kind(p)
    rows = [d.model_dump(mode="json") for d in demos]
    if kind == "jsonl":
        text = "".join(json.dumps(r, separators=(",", ":")) + "\n" for r in rows)
        if append and p.is_file():
            return _append_jsonl(p, text.encode("utf-8"))
        write_text_atomic(p, text)
        return len(rows)
    old = read_demos(p) if append and p.is_file() else []
    every = [*(d.model_dump(mode="json") for d in old), *rows]
    pa, pq = pyarrow_modules()
    import io

    buf = io.BytesIO()
    pq.write_table(pa.Table.from_pylist(every), buf)
    write_bytes_atomic(p, buf.getvalue())
    return len(every)


def _append_jsonl(path: Path, data: bytes) -> int:
    """Append whole lines in one write, fsynced; a write that fails is cut back off, so
    the file keeps only whole records. A file whose last line is unterminated (cut by
    something else) is refused rather than joined onto. Returns the records it holds."""
    import os

    with open(path, "r+b") as fh:
        size = fh.seek(0, os.SEEK_END)
        if size:
            fh.seek(size - 1)
            if fh.read(1) != b"\n":
                raise InputError([Diagnostic(Location(str(path)), "demo-json",
                                             "the last record is unterminated (an "
                                             "interrupted write?): fix or remove it "
                                             "before appending")])
        try:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        except BaseException:
            fh.truncate(size)
            raise
        fh.seek(0)
        return sum(1 for line in fh if line.strip())
