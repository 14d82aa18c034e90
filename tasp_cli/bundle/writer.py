"""Write a bundle atomically: a temporary directory beside the target, then a rename.

Why: a bundle is consumed by other programs (``tasp simulate``, a robot, CI). A run
interrupted at any point (Ctrl-C, a crash, a full disk) must leave no bundle or the
previous complete one, never a half-written directory.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from tasp_cli.bundle.format import BundleInfo, Plan


def canonical_json(data: Any) -> bytes:
    """Deterministic JSON: sorted keys, fixed separators, trailing newline."""
    return (json.dumps(data, sort_keys=True, indent=1, separators=(",", ": "),
                       ensure_ascii=False, allow_nan=False) + "\n").encode("utf-8")


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _check_rel(rel: str) -> None:
    p = Path(rel)
    if p.is_absolute() or ".." in p.parts or not p.parts:
        raise ValueError(f"bundle file path {rel!r} must be relative and inside the bundle")


def write_bundle(out: str | Path, info: BundleInfo, plan: Plan, files: Mapping[str, bytes],
                 *, overwrite: bool = True) -> Path:
    """Write ``plan.json``, the extra ``files`` and ``bundle.json`` (with every file's
    hash) into ``out`` atomically; return the final path.

    An existing bundle at ``out`` is replaced only once the new one is complete.
    """
    target = Path(out)
    parent = target.parent if str(target.parent) else Path(".")
    parent.mkdir(parents=True, exist_ok=True)
    if target.exists() and not overwrite:
        raise FileExistsError(str(target))
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=parent))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)      # mkdtemp makes it private; a bundle is shared
    try:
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
        _replace_dir(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return target


def _replace_dir(new: Path, target: Path) -> None:
    """Rename ``new`` to ``target``; an old ``target`` is moved aside first and removed
    after, so at every instant ``target`` is either the old or the new complete bundle
    (or, for a moment between the two renames, absent)."""
    if not target.exists():
        os.replace(new, target)
        return
    if not target.is_dir() or target.is_symlink():
        raise FileExistsError(f"{target} exists and is not a bundle directory")
    if not (target / "bundle.json").is_file() and any(target.iterdir()):
        raise FileExistsError(f"{target} exists and is not a tasp bundle; not replacing it")
    old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent))
    os.rmdir(old)
    os.replace(target, old)
    try:
        os.replace(new, target)
    except BaseException:
        os.replace(old, target)
        raise
    shutil.rmtree(old, ignore_errors=True)
