"""Read and verify a bundle without ever following a path out of its directory.

Why so careful: bundles travel. A bundle is untrusted input: its files are read only
by relative paths checked to stay inside the bundle (no ``..``, no absolute paths, no
symbolic links anywhere), its JSON is validated by the format models, and the hashes
in ``bundle.json`` are checked against the bytes, so an edited trajectory or input is
detected. Every problem is an InputError (exit 2) naming the file.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from tasp_cli.bundle.format import FORMAT_VERSION, BundleInfo, Plan
from tasp_cli.bundle.writer import sha256
from tasp_cli.errors import Diagnostic, InputError, Location

MAX_FILE_BYTES = 512 * 1024 * 1024


@dataclass
class Bundle:
    root: Path
    info: BundleInfo
    plan: Plan

    def path(self, rel: str) -> Path:
        """The real path of a file of the bundle, checked to stay inside it."""
        return safe_path(self.root, rel)

    def read_bytes(self, rel: str) -> bytes:
        return read_inside(self.root, rel)


def _err(root: Path, rel: str, code: str, message: str) -> InputError:
    return InputError([Diagnostic(Location(str(root / rel) if rel else str(root)), code,
                                  message)])


def safe_path(root: Path, rel: str) -> Path:
    """Resolve ``rel`` inside ``root``; refuse absolute paths, '..' and symlinks."""
    p = Path(rel)
    if not rel or p.is_absolute() or ".." in p.parts:
        raise _err(root, rel, "bundle-path", f"path {rel!r} leaves the bundle directory")
    cur = root
    for part in p.parts:
        cur = cur / part
        if cur.is_symlink():
            raise _err(root, rel, "bundle-path", "symbolic links are not allowed in a bundle")
    real_root = root.resolve()
    real = cur.resolve()
    if real != real_root and real_root not in real.parents:
        raise _err(root, rel, "bundle-path", f"path {rel!r} leaves the bundle directory")
    return cur


def read_inside(root: Path, rel: str) -> bytes:
    path = safe_path(root, rel)
    if not path.is_file():
        raise _err(root, rel, "bundle-incomplete", "missing file (the bundle is incomplete)")
    if path.stat().st_size > MAX_FILE_BYTES:
        raise _err(root, rel, "bundle-too-large", "file is larger than a bundle file may be")
    return path.read_bytes()


def _json(root: Path, rel: str) -> Any:
    raw = read_inside(root, rel)
    try:
        return json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _err(root, rel, "bundle-corrupt", f"not valid JSON: {exc}") from None


def _validate(root: Path, rel: str, model: Any, data: Any) -> Any:
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        diags = []
        for e in exc.errors()[:20]:
            where = ".".join(str(x) for x in e["loc"]) or "(top level)"
            diags.append(Diagnostic(Location(str(root / rel)), "bundle-corrupt",
                                    f"{where}: {e['msg']}"))
        raise InputError(diags) from None


def read_bundle(path: str | Path, *, verify: bool = True) -> Bundle:
    """Read a bundle directory; with ``verify`` check every listed file's SHA-256."""
    root = Path(path)
    if not root.exists():
        raise _err(root, "", "file-not-found", "no such bundle directory")
    if root.is_symlink() or not root.is_dir():
        raise _err(root, "", "not-a-bundle", "a bundle is a directory written by 'tasp plan'")
    if not (root / "bundle.json").is_file():
        raise _err(root, "bundle.json", "not-a-bundle",
                   "missing bundle.json: not a tasp bundle, or an incomplete one")
    meta = _json(root, "bundle.json")
    if isinstance(meta, dict) and meta.get("format_version") not in (None, FORMAT_VERSION):
        raise _err(root, "bundle.json", "bundle-version",
                   f"bundle format version {meta.get('format_version')!r} is not supported "
                   f"(this tasp reads version {FORMAT_VERSION})")
    info: BundleInfo = _validate(root, "bundle.json", BundleInfo, meta)
    if "plan.json" not in info.files:
        raise _err(root, "bundle.json", "bundle-corrupt", "bundle.json does not list plan.json")
    if verify:
        bad = []
        for rel, digest in sorted(info.files.items()):
            if sha256(read_inside(root, rel)) != digest:
                bad.append(rel)
        if bad:
            raise InputError([Diagnostic(Location(str(root / rel)), "bundle-modified",
                                         "contents do not match the hash in bundle.json "
                                         "(the file was changed after planning)")
                              for rel in bad])
    plan: Plan = _validate(root, "plan.json", Plan, _json(root, "plan.json"))
    return Bundle(root, info, plan)
