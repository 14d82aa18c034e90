"""The checks that come before parsing: what a path is, how big, whether it is text.

Why apart from the YAML reader: these are about the file, not its content, and the
cross-reference checks need the same forgiving ``is_file`` for the paths users write
(a URDF, a mesh): a name too long for the file system is an answer, not a crash.
"""

from __future__ import annotations

import os
from pathlib import Path

from tasp_cli.errors import Diagnostic, InputError, Location

#: Files larger than this are refused before parsing (override with TASP_MAX_FILE_BYTES).
DEFAULT_MAX_BYTES = 4 * 1024 * 1024


def display_path(path: Path) -> str:
    """Show paths relative to the working directory when that is shorter."""
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return str(path)
    return rel if len(rel) <= len(str(path)) else str(path)


def max_bytes() -> int:
    """The size cap: TASP_MAX_FILE_BYTES when set to a number, else DEFAULT_MAX_BYTES."""
    raw = os.environ.get("TASP_MAX_FILE_BYTES")
    if raw and raw.isdigit():
        return int(raw)
    return DEFAULT_MAX_BYTES


def is_file(path: Path) -> bool:
    """``path.is_file()`` that answers False instead of raising (a name too long for the
    file system, an embedded NUL): user-written paths are input, not trusted."""
    try:
        return path.is_file()
    except (OSError, ValueError):
        return False


def is_dir(path: Path) -> bool:
    """``path.is_dir()`` that answers False instead of raising, like ``is_file``."""
    try:
        return path.is_dir()
    except (OSError, ValueError):
        return False


def file_error(path: Path, code: str, message: str, line: int = 0, col: int = 0
               ) -> InputError:
    """An InputError with one diagnostic about ``path`` (line 0: the file as a whole)."""
    return InputError([Diagnostic(Location(display_path(path), line, col), code, message)])


def read_text(path: Path) -> str:
    """Read a UTF-8 text file with the checks that must come before parsing."""
    try:
        exists = path.exists()
    except (OSError, ValueError) as exc:
        raise file_error(path, "unreadable", f"cannot use this path: {exc}") from None
    if not exists:
        raise file_error(path, "file-not-found", "no such file")
    if is_dir(path):
        raise file_error(path, "not-a-file", "is a directory, expected a YAML file")
    if not is_file(path):
        raise file_error(path, "not-a-file", "is not a regular file")
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise file_error(path, "unreadable", f"cannot read file: {exc.strerror}") from None
    cap = max_bytes()
    limit = f"over the {cap}-byte limit (set TASP_MAX_FILE_BYTES to raise it)"
    if size > cap:
        raise file_error(path, "file-too-large", f"file is {size} bytes, {limit}")
    try:
        with path.open("rb") as fh:  # bounded: a file may grow, or report size 0 (/proc)
            raw = fh.read(cap + 1)
    except OSError as exc:
        raise file_error(path, "unreadable", f"cannot read file: {exc.strerror}") from None
    if len(raw) > cap:
        raise file_error(path, "file-too-large", f"file is {limit}")
    nul = raw.find(b"\x00")
    if nul >= 0:
        line = raw.count(b"\n", 0, nul) + 1
        col = nul - (raw.rfind(b"\n", 0, nul) + 1) + 1
        raise file_error(path, "binary-file", "file contains NUL bytes: not a YAML text file",
                         line, col)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        col = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise file_error(path, "not-utf8", "file is not valid UTF-8 text", line, col) from None
