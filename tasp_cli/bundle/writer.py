"""Write a bundle atomically: a temporary directory beside the target, then a rename.

Why: a bundle is consumed by other programs (``tasp simulate``, a robot, CI). A run
interrupted at any point (Ctrl-C, a crash, a full disk) must leave no bundle or the
previous complete one, never a half-written directory.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from tasp_cli.bundle.format import BundleInfo, Plan
from tasp_cli.bundle.target import check_target, contents, judge

#: a list of numbers only, as json.dumps(indent=1) lays it out (one number a line)
_NUMBERS = re.compile(r"\[\n *(-?[0-9][0-9.eE+-]*(?:,\n *-?[0-9][0-9.eE+-]*)*)\n *\]")


def canonical_json(data: Any) -> bytes:
    """Deterministic JSON: sorted keys, fixed separators, trailing newline, and lists of
    numbers (positions, velocities, poses) on one line: trajectories are most of a
    plan, and a number a line tripled its size. A newline inside a JSON string is
    written escaped, so the pattern can only meet the layout's own newlines."""
    text = json.dumps(data, sort_keys=True, indent=1, separators=(",", ": "),
                      ensure_ascii=False, allow_nan=False)
    text = _NUMBERS.sub(lambda m: "[" + re.sub(r",\n *", ", ", m.group(1)) + "]", text)
    return (text + "\n").encode("utf-8")


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _check_rel(rel: str) -> None:
    p = Path(rel)
    if p.is_absolute() or ".." in p.parts or not p.parts:
        raise ValueError(f"bundle file path {rel!r} must be relative and inside the bundle")


def write_bundle(out: str | Path, info: BundleInfo, plan: Plan, files: Mapping[str, bytes],
                 *, force: bool = False) -> Path:
    """Write ``plan.json``, the extra ``files`` and ``bundle.json`` (with every file's
    hash) into ``out`` atomically; return the final path.

    An existing ``out`` is replaced only if ``bundle/target.py`` judges it a bundle whose
    every file is its own (``force``: a bundle with other files too), and only once the
    new one is complete; otherwise InputError (exit 2) and nothing is touched.
    """
    target = check_target(Path(out), force=force)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial",
                                dir=target.parent))
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)      # mkdtemp makes it private; a bundle is shared
        contents: dict[str, bytes] = {"plan.json": canonical_json(plan.model_dump(
            mode="json", by_alias=True))}
        for rel, data in files.items():
            _check_rel(rel)
            if rel in ("plan.json", "bundle.json"):
                raise ValueError(f"{rel} is written by the bundle writer itself")
            contents[rel] = data
        hashes: dict[str, str] = {}
        for rel in sorted(contents):
            path = tmp / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "wb") as fh:
                fh.write(contents[rel])
                fh.flush()
                os.fsync(fh.fileno())
            hashes[rel] = sha256(contents[rel])
        final_info = info.model_copy(update={"files": hashes})
        (tmp / "bundle.json").write_bytes(canonical_json(final_info.model_dump(mode="json")))
        _replace_dir(tmp, target, force)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return Path(out)


def _replace_dir(new: Path, target: Path, force: bool) -> None:
    """Put the complete bundle ``new`` at ``target``: at every instant ``target`` is the
    old folder or the new bundle, and the old folder is deleted only once it is judged
    (again, after the swap: files added while planning ran count) to hold nothing but a
    bundle's own files."""
    if not os.path.lexists(target):
        os.rename(new, target)       # an empty folder made meanwhile is replaced: no loss
        _fsync_dir(target.parent)
        return
    check_target(target, force=force)
    new_inode = os.stat(new).st_ino
    try:
        swap_dirs(new, target)
        judge(target, contents(new), force=force)   # ``new`` now holds the old folder
    except BaseException:
        if os.stat(target).st_ino == new_inode:   # swapped: put the old folder back
            swap_dirs(new, target)
        raise
    _fsync_dir(target.parent)
    shutil.rmtree(new, ignore_errors=True)


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def swap_dirs(a: Path, b: Path) -> None:
    """Exchange two directories of one file system: atomically with Linux's
    ``renameat2(RENAME_EXCHANGE)``, else by three renames (not atomic; restored on error)."""
    if _exchange(a, b):
        return
    aside = Path(tempfile.mkdtemp(prefix=f".{b.name}.", suffix=".old", dir=b.parent))
    os.rmdir(aside)
    os.rename(b, aside)
    try:
        os.rename(a, b)
    except BaseException:
        os.rename(aside, b)
        raise
    os.rename(aside, a)


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """True if the kernel swapped ``a`` and ``b``; False if it cannot (then nothing moved)."""
    import ctypes
    import errno

    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    rc = fn(_AT_FDCWD, os.fsencode(str(a)), _AT_FDCWD, os.fsencode(str(b)), _RENAME_EXCHANGE)
    if rc == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))
