"""May a bundle be written at this path? Decided by what is there, before any work.

Why: ``tasp plan -o DIR`` replaces ``DIR``. Replacing is safe only when everything in
``DIR`` is a previous bundle's own, hash-checked content: a folder is recognised as a
bundle by its manifest (``bundle.json`` of format ``tasp-bundle`` with an integer
version and a ``files`` table of SHA-256 digests, its ``plan.json`` matching its
digest), never by a file name, and every file in it must be listed there with a
matching digest. Anything else in the folder is the
user's and would be lost, so it is refused (exit 2) with the list of what would go.
``force`` lets a bundle holding unlisted or edited files be replaced; it never makes a
folder that is not a bundle, a file, a symbolic link or the working directory
replaceable.

The same check runs twice: before planning (so a refusal costs nothing) and again on
the old folder just before and just after it is swapped out (so files added while
planning ran are not lost either).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path

from tasp_cli.errors import Diagnostic, InputError, Location, describe_mode

#: bundle.json larger than this is not one tasp wrote (it lists files, not data).
MAX_MANIFEST_BYTES = 16 * 1024 * 1024
_HEX64 = re.compile(r"[0-9a-f]{64}")
_SHOWN = 8


@dataclass(frozen=True)
class Contents:
    """What a folder holds, as far as replacing it is concerned."""

    is_bundle: bool
    #: files (and links, devices...) not listed in bundle.json, relative paths
    unlisted: list[str] = field(default_factory=list)
    #: listed files whose bytes differ from their recorded digest
    modified: list[str] = field(default_factory=list)
    empty: bool = False

    @property
    def at_risk(self) -> list[str]:
        return sorted(self.unlisted + self.modified)


def refused(path: Path, message: str) -> InputError:
    return InputError([Diagnostic(Location(str(path)), "output-refused",
                                  f"refusing to write the bundle here: {message}")])


def bundle_manifest(folder: Path) -> dict[str, str] | None:
    """The ``files`` table of ``folder/bundle.json`` if it is a tasp bundle manifest."""
    meta = folder / "bundle.json"
    try:
        st = meta.lstat()
        if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_MANIFEST_BYTES:
            return None
        data = json.loads(meta.read_bytes().decode("utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != "tasp-bundle":
        return None
    version, files = data.get("format_version"), data.get("files")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        return None
    if not isinstance(files, dict) or "plan.json" not in files:
        return None
    if not all(isinstance(k, str) and isinstance(v, str) and _HEX64.fullmatch(v)
               for k, v in files.items()):
        return None
    return files


def _digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        while chunk := fh.read(1 << 20):
            h.update(chunk)
    return h.hexdigest()


def _intact(path: Path, digest: str) -> bool:
    try:
        return stat.S_ISREG(path.lstat().st_mode) and _digest(path) == digest
    except OSError:
        return False


def _walk(folder: Path) -> list[tuple[str, os.stat_result]]:
    """Every entry below ``folder`` (never following links), as (relative path, lstat)."""
    out: list[tuple[str, os.stat_result]] = []
    stack = [folder]
    while stack:
        cur = stack.pop()
        with os.scandir(cur) as it:
            for entry in it:
                st = entry.stat(follow_symlinks=False)
                rel = Path(entry.path).relative_to(folder).as_posix()
                out.append((rel, st))
                if stat.S_ISDIR(st.st_mode):
                    stack.append(Path(entry.path))
    return sorted(out)


def contents(folder: Path) -> Contents:
    """Classify an existing directory (not a link): empty, a clean bundle, or at risk."""
    entries = _walk(folder)
    if not entries:
        return Contents(is_bundle=False, empty=True)
    files = bundle_manifest(folder)
    if files is not None and not _intact(folder / "plan.json", files["plan.json"]):
        files = None  # its own plan is missing or not the one it lists: not tasp's writing
    if files is None:
        return Contents(is_bundle=False,
                        unlisted=[r for r, st in entries if not stat.S_ISDIR(st.st_mode)]
                        or [r for r, _ in entries])
    unlisted, modified = [], []
    for rel, st in entries:
        if stat.S_ISDIR(st.st_mode) or rel == "bundle.json":
            continue
        if rel not in files or not stat.S_ISREG(st.st_mode):
            unlisted.append(rel)
        elif _digest(folder / rel) != files[rel]:
            modified.append(rel)
    return Contents(is_bundle=True, unlisted=unlisted, modified=modified)


def _listing(names: list[str]) -> str:
    shown = ", ".join(names[:_SHOWN])
    return shown + (f" and {len(names) - _SHOWN} more" if len(names) > _SHOWN else "")


def judge(path: Path, found: Contents, *, force: bool) -> None:
    """Raise the refusal for ``found`` at ``path``, or return if replacing it is safe."""
    if found.empty:
        return
    if not found.is_bundle:
        raise refused(path, "a folder that is not a tasp bundle (no bundle.json of format "
                      "'tasp-bundle' listing its files); replacing it would delete "
                      f"{len(found.at_risk)} file(s): {_listing(found.at_risk)}. Choose a new "
                      "or empty folder (--force never replaces a folder that is not a bundle)")
    if found.at_risk and not force:
        parts = []
        if found.unlisted:
            parts.append(f"{len(found.unlisted)} file(s) the bundle does not list: "
                         f"{_listing(found.unlisted)}")
        if found.modified:
            parts.append(f"{len(found.modified)} file(s) changed since planning: "
                         f"{_listing(found.modified)}")
        raise refused(path, "a tasp bundle, but replacing it would lose "
                      + "; and ".join(parts)
                      + ". Move them out, or pass --force to replace the bundle anyway")


def _contains_cwd(path: Path) -> bool:
    try:
        here = Path.cwd().resolve()
        there = path.resolve()
    except OSError:
        return False
    return here == there or there in here.parents


def check_target(out: Path, *, force: bool = False) -> Path:
    """Refuse (InputError, exit 2) an output path a bundle may not replace; return the
    absolute path the writer will use. Called before any planning work."""
    path = Path(os.path.abspath(out))
    try:
        st = path.lstat()
    except (FileNotFoundError, NotADirectoryError):
        st = None
    except OSError as exc:
        raise refused(out, f"cannot use {out}: {exc.strerror}") from None
    if st is None:
        _check_parent(out, path)
        return path
    if stat.S_ISLNK(st.st_mode):
        raise refused(out, "a symbolic link; tasp does not write through links "
                      "(name the real folder)")
    if not stat.S_ISDIR(st.st_mode):
        raise refused(out, f"{describe_mode(st.st_mode)}, not a bundle folder")
    if _contains_cwd(path):
        raise refused(out, "the working directory or a folder containing it; a bundle is "
                      "replaced by swapping folders, which would leave your shell in a "
                      "deleted folder: run tasp from outside it")
    try:
        found = contents(path)
    except OSError as exc:
        raise refused(out, f"cannot read {out}: {exc.strerror}") from None
    judge(out, found, force=force)
    _check_parent(out, path)
    return path


def _check_parent(out: Path, path: Path) -> None:
    """The nearest existing ancestor must be a writable directory (parents are made)."""
    for parent in path.parents:
        try:
            st = parent.stat()
        except (FileNotFoundError, NotADirectoryError):  # a file further up is found next
            continue
        except OSError as exc:
            raise refused(out, f"cannot use {parent}: {exc.strerror}") from None
        if not stat.S_ISDIR(st.st_mode):
            raise refused(out, f"{parent} is {describe_mode(st.st_mode)}, not a folder")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise refused(out, f"cannot create files in {parent}: permission denied")
        return


#: What ``tasp simulate --record`` writes (simulate/record.py): numbered keyframes, their
#: index keyframes.json, run.gif.
RECORDING = re.compile(r"\d{3}_[a-z0-9_]*\.png|run\.gif|keyframes\.json")


def check_record_folder(out: Path) -> None:
    """``--record DIR`` may be absent, empty, or hold only an earlier recording's files
    (which it overwrites); anything else is refused (exit 2) before the run starts."""
    path = Path(os.path.abspath(out))
    try:
        st = path.lstat()
    except (FileNotFoundError, NotADirectoryError):
        _check_parent(out, path)
        return
    except OSError as exc:
        raise refused(out, f"cannot use {out}: {exc.strerror}") from None
    if stat.S_ISLNK(st.st_mode) or not stat.S_ISDIR(st.st_mode):
        raise refused(out, f"{describe_mode(st.st_mode)}, not a folder for the recording")
    try:
        others = [r for r, s in _walk(path) if not (stat.S_ISREG(s.st_mode)
                                                    and RECORDING.fullmatch(r))]
    except OSError as exc:
        raise refused(out, f"cannot read {out}: {exc.strerror}") from None
    if others:
        raise InputError([Diagnostic(Location(str(out)), "output-refused",
                                     "refusing to write the recording here: the folder holds "
                                     f"{len(others)} file(s) that are not an earlier "
                                     f"recording: {_listing(others)}. Choose a new or empty "
                                     "folder")])
