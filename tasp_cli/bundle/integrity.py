"""The checks that make a bundle safe to read, before any of its steps runs.

Why all of them up front: a bundle is untrusted input (it travels), and a check made
only when a step needs a file turns a tampered bundle into a failed step (exit 4) after
code has run. ``tasp inspect`` and ``tasp simulate`` refuse, with exit 2:

- a ``..`` segment or an absolute path in any string of ``bundle.json`` or
  ``plan.json`` (keys included);
- a symbolic link, a FIFO, a device or any other non-regular entry in the folder;
- a file the bundle does not list in ``bundle.json`` ``files``;
- a file reference of its inputs (the manifest, URDFs, meshes, trajectories, the
  meshes a URDF names, a skill's ``weights`` or other path parameters) that resolves
  outside the bundle or to a file it does not list;
- any listed file whose SHA-256 differs (``reader.py``).
"""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Iterator
from pathlib import Path, PurePosixPath, PureWindowsPath
from typing import Any

from tasp_cli.errors import Diagnostic, InputError, Location, describe_mode

_DRIVE = re.compile(r"^[A-Za-z]:[\\/]")


def _diag(root: Path, rel: str, code: str, message: str) -> Diagnostic:
    return Diagnostic(Location(str(root / rel) if rel else str(root)), code, message)


def escapes(text: str) -> bool:
    """True if ``text`` read as a path is absolute or has a '..' segment (POSIX or
    Windows spelling): such a string may not appear anywhere in a bundle's JSON."""
    if text.startswith(("/", "\\", "~")) or _DRIVE.match(text):
        return True
    return ".." in PurePosixPath(text).parts or ".." in PureWindowsPath(text).parts


def _strings(node: Any, where: tuple[Any, ...] = ()) -> Iterator[tuple[tuple[Any, ...], str]]:
    if isinstance(node, str):
        yield where, node
    elif isinstance(node, dict):
        for k, v in node.items():
            yield (*where, k), str(k)
            yield from _strings(v, (*where, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _strings(v, (*where, i))


def check_json_paths(root: Path, rel: str, data: Any) -> None:
    """Refuse a JSON document of the bundle holding an escaping path string."""
    bad = [_diag(root, rel, "bundle-path",
                 f"{'.'.join(str(x) for x in where) or '(top level)'}: {text[:120]!r} is "
                 "absolute or contains '..': a bundle names only paths inside itself")
           for where, text in _strings(data) if escapes(text)]
    if bad:
        raise InputError(bad[:20])


def check_tree(root: Path, listed: set[str]) -> None:
    """Every entry below ``root`` is a directory or a listed regular file; no links."""
    bad: list[Diagnostic] = []
    stack = [root]
    while stack:
        cur = stack.pop()
        try:
            entries = sorted(os.scandir(cur), key=lambda e: e.name)
        except OSError as exc:
            raise InputError([_diag(root, cur.relative_to(root).as_posix(), "bundle-corrupt",
                                    f"cannot list the folder: {exc.strerror}")]) from None
        for entry in entries:
            rel = Path(entry.path).relative_to(root).as_posix()
            mode = entry.stat(follow_symlinks=False).st_mode
            if stat.S_ISDIR(mode):
                stack.append(Path(entry.path))
            elif not stat.S_ISREG(mode):
                bad.append(_diag(root, rel, "bundle-path", f"is {describe_mode(mode)}: a "
                                 "bundle holds only regular files and folders"))
            elif rel != "bundle.json" and rel not in listed:
                bad.append(_diag(root, rel, "bundle-unlisted", "file is not listed in "
                                 "bundle.json (added after planning?): refusing the bundle"))
    if bad:
        raise InputError(bad[:20])


def check_references(root: Path, listed: set[str], refs: list[tuple[str, Path]]) -> None:
    """Each (what, absolute path) an input names is inside the bundle and listed."""
    real_root = Path(os.path.abspath(root))
    bad = []
    for what, path in refs:
        p = Path(os.path.normpath(os.path.abspath(path)))
        if p != real_root and real_root not in p.parents:
            bad.append(_diag(root, "", "bundle-path", f"{what} resolves outside the bundle "
                             f"({p}): a bundle's inputs name only files inside it"))
            continue
        rel = p.relative_to(real_root).as_posix()
        if rel not in listed:
            bad.append(_diag(root, rel, "bundle-incomplete", f"{what} is not a file the "
                             "bundle lists"))
    if bad:
        raise InputError(bad[:20])
