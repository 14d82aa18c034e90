"""Read and verify a bundle without ever following a path out of its directory.

Why so careful: bundles travel. A bundle is untrusted input: every check of
``integrity.py`` (no escaping path string in its JSON, no link or unlisted file, every
input reference inside it) and of the hashes in ``bundle.json`` passes before anything
else reads it, and its JSON is validated by the format models. Its problem is loaded
confined to the bundle folder (``manifest/references.py`` ``load_confined``), so a
reference out of it is refused before the file is opened, and ``check_references``
checks what it names. Every problem is an InputError (exit 2) naming the file.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from tasp_cli.bundle import integrity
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

    def input_path(self, role: str) -> str:
        rel = next((i.path for i in self.info.inputs if i.role == role), None)
        if rel is None:
            raise _err(self.root, "bundle.json", "bundle-incomplete",
                       f"bundle.json lists no {role} input")
        return rel

    def check_references(self, refs: list[tuple[str, Path]]) -> None:
        """Every (what, path) the bundle's inputs name is inside it and listed."""
        integrity.check_references(self.root, set(self.info.files), refs)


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
    integrity.check_json_paths(root, "bundle.json", meta)
    if isinstance(meta, dict) and meta.get("format_version") not in (None, FORMAT_VERSION):
        raise _err(root, "bundle.json", "bundle-version",
                   f"bundle format version {meta.get('format_version')!r} is not supported "
                   f"(this tasp reads version {FORMAT_VERSION}): plan it again with this tasp")
    info: BundleInfo = _validate(root, "bundle.json", BundleInfo, meta)
    if "plan.json" not in info.files:
        raise _err(root, "bundle.json", "bundle-corrupt", "bundle.json does not list plan.json")
    integrity.check_tree(root, set(info.files))
    for rel in info.files:
        safe_path(root, rel)
    for i, inp in enumerate(info.inputs):
        if info.files.get(inp.path) != inp.sha256:
            raise _err(root, "bundle.json", "bundle-corrupt", f"inputs.{i}: {inp.path!r} is "
                       "not listed in files with the same SHA-256")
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
    raw_plan = _json(root, "plan.json")
    integrity.check_json_paths(root, "plan.json", raw_plan)
    plan: Plan = _validate(root, "plan.json", Plan, raw_plan)
    return Bundle(root, info, plan)
