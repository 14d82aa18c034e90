"""The checks that come before parsing: what a path is, how big, whether it is text.

Why apart from the YAML reader: these are about the file, not its content, and the
cross-reference checks need the same forgiving ``is_file`` for the paths users write
(a URDF, a mesh): a name too long for the file system is an answer, not a crash.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
from collections.abc import Iterator
from contextvars import ContextVar
from pathlib import Path

from tasp_cli.errors import Diagnostic, InputError, Location, describe_mode

#: Files larger than this are refused before parsing (override with TASP_MAX_FILE_BYTES).
DEFAULT_MAX_BYTES = 4 * 1024 * 1024


#: While a bundle is read, the folder every file reference must stay inside (see
#: ``confined_to``); None otherwise.
_CONFINE: ContextVar[Path | None] = ContextVar("tasp_confine", default=None)


@contextlib.contextmanager
def confined_to(root: Path) -> Iterator[None]:
    """Within this block, a file reference that leaves ``root`` is an error, found before
    the file is opened. Why lexical: a bundle holds no symbolic links (the reader refuses
    them), so normalising ``..`` away is exact."""
    token = _CONFINE.set(Path(os.path.abspath(root)))
    try:
        yield
    finally:
        _CONFINE.reset(token)


def outside_confinement(path: Path) -> Path | None:
    """The confining folder if ``path`` leaves it, else None (also when not confined)."""
    root = _CONFINE.get()
    if root is None:
        return None
    p = Path(os.path.normpath(os.path.abspath(path)))
    return None if p == root or root in p.parents else root


def what_is(path: Path) -> tuple[str, str] | None:
    """None for a readable regular file; else (code, words) saying what the path is:
    ``file-not-found`` (words ''), ``not-a-file`` ('is a directory', 'is a FIFO'...),
    ``symlink-loop``, ``outside-bundle`` or ``unreadable``. Never opens the file."""
    root = outside_confinement(path)
    if root is not None:
        return "outside-bundle", f"resolves outside the bundle folder {display_path(root)}"
    try:
        st = os.stat(path)
    except FileNotFoundError:
        try:
            if stat.S_ISLNK(os.lstat(path).st_mode):
                return "file-not-found", "is a symbolic link to a file that does not exist"
        except OSError:
            pass
        return "file-not-found", ""
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            return "symlink-loop", "is a loop of symbolic links"
        if exc.errno == errno.ENOTDIR:
            return "file-not-found", ""
        return "unreadable", f"cannot be used: {exc.strerror}"
    except ValueError:  # an embedded NUL
        return "unreadable", "is not a valid path (it contains a NUL character)"
    if not stat.S_ISREG(st.st_mode):
        return "not-a-file", f"is {describe_mode(st.st_mode)}, not a regular file"
    return None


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
    bad = what_is(path)
    if bad is not None:
        code, words = bad
        raise file_error(path, code, words or "no such file")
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
