"""What a mesh file is, read from its header and checked against its size: no trimesh.

Why before any loader: a mesh is input like any other. A binary STL whose header
claims 50 million triangles, a PNG renamed ``.obj`` or a truncated PLY must be an
error naming the file, found in milliseconds by ``tasp validate``, not an exception,
a hang or gigabytes of memory inside a mesh library. So the size is capped before the
file is read, the format is decided from the content as well as the extension (they
must agree), and every count a header declares is checked against the bytes the file
actually has. ``world/meshload.py`` runs this first, then trimesh.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

#: Mesh files larger than this are refused before reading (TASP_MAX_MESH_BYTES overrides).
DEFAULT_MAX_MESH_BYTES = 64 * 1024 * 1024
#: Formats tasp reads (numpy-only readers in trimesh), by extension.
FORMATS = {".stl": "stl", ".obj": "obj", ".ply": "ply", ".off": "off"}
_PLY_SIZES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2,
              "int16": 2, "uint16": 2, "int": 4, "uint": 4, "int32": 4, "uint32": 4,
              "float": 4, "float32": 4, "double": 8, "float64": 8}
_MAGIC = [(b"\x89PNG", "a PNG image"), (b"\xff\xd8\xff", "a JPEG image"),
          (b"PK\x03\x04", "a ZIP archive"), (b"glTF", "a binary glTF (GLB) file"),
          (b"%PDF", "a PDF document"), (b"\x7fELF", "an executable"),
          (b"<?xml", "an XML document"), (b"<COLLADA", "a COLLADA document")]


class MeshError(Exception):
    """The file is not a mesh tasp can read; the message says why."""


@dataclass(frozen=True)
class MeshInfo:
    format: str          # "stl", "obj", "ply", "off"
    encoding: str        # "binary" or "ascii"
    vertices: int | None
    faces: int | None


def max_mesh_bytes() -> int:
    raw = os.environ.get("TASP_MAX_MESH_BYTES")
    return int(raw) if raw and raw.isdigit() else DEFAULT_MAX_MESH_BYTES


def _head(path: Path, size: int) -> bytes:
    with open(path, "rb") as fh:
        return fh.read(min(size, 4096))


def inspect_mesh(path: Path) -> MeshInfo:
    """The mesh's format and declared counts; MeshError if it is not a readable mesh."""
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise MeshError(f"unsupported mesh format '{path.suffix or '(no extension)'}' "
                        f"(tasp reads {', '.join(sorted(FORMATS))})")
    size = path.stat().st_size
    cap = max_mesh_bytes()
    if size > cap:
        raise MeshError(f"mesh file is {size} bytes, over the {cap}-byte limit (set "
                        "TASP_MAX_MESH_BYTES to raise it)")
    if size == 0:
        raise MeshError("mesh file is empty")
    head = _head(path, size)
    for magic, what in _MAGIC:
        if head.startswith(magic):
            raise MeshError(f"named {path.suffix} but the content is {what}, not a mesh")
    if fmt == "stl":
        return _stl(path, head, size)
    if fmt == "ply":
        return _ply(head, size)
    text = _text(path)
    return _obj(text) if fmt == "obj" else _off(text)


def _text(path: Path) -> str:
    """A text mesh as UTF-8 (the size is capped already); a text format holding NUL
    bytes or other encodings is refused rather than guessed at."""
    raw = path.read_bytes()
    if b"\x00" in raw:
        raise MeshError(f"named {path.suffix} (a text format) but the content is binary")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise MeshError(f"not UTF-8 text at byte {exc.start}: a {path.suffix} mesh is "
                        "read as UTF-8") from None


def _stl(path: Path, head: bytes, size: int) -> MeshInfo:
    if size >= 84:
        n = int.from_bytes(head[80:84], "little")
        if size == 84 + 50 * n:
            if n == 0:
                raise MeshError("binary STL with no triangles")
            return MeshInfo("stl", "binary", 3 * n, n)
    if head.lstrip().lower().startswith(b"solid") and b"\x00" not in head:
        text = _text(path)
        facets = len(re.findall(r"^\s*facet\b", text, re.MULTILINE | re.IGNORECASE))
        loops = len(re.findall(r"^\s*vertex\b", text, re.MULTILINE | re.IGNORECASE))
        if facets == 0:
            raise MeshError("ASCII STL with no facets")
        if loops != 3 * facets:
            raise MeshError(f"ASCII STL has {facets} facets but {loops} vertices "
                            f"(expected {3 * facets}): truncated or not triangles")
        return MeshInfo("stl", "ascii", loops, facets)
    if size < 84:
        raise MeshError(f"too short for a binary STL ({size} bytes, the header alone is 84)"
                        " and not an ASCII STL")
    n = int.from_bytes(head[80:84], "little")
    raise MeshError(f"binary STL header declares {n} triangles, which needs "
                    f"{84 + 50 * n} bytes, but the file has {size}")


def _ply(head: bytes, size: int) -> MeshInfo:
    end = head.find(b"end_header")
    if not head.startswith(b"ply") or end < 0:
        raise MeshError("not a PLY file: it must start with 'ply' and have an 'end_header' "
                        "line within its first 4 KB")
    try:
        lines = head[:end].decode("ascii").splitlines()
    except UnicodeDecodeError:
        raise MeshError("PLY header is not ASCII text") from None
    fmt = next((ln.split()[1] for ln in lines if ln.startswith("format ")
                and len(ln.split()) > 1), None)
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise MeshError(f"PLY format {fmt!r} is not ascii or binary")
    counts: dict[str, int] = {}
    row: dict[str, int] = {}
    current = None
    for ln in lines:
        parts = ln.split()
        if parts[:1] == ["element"] and len(parts) == 3 and parts[2].isdigit():
            current = parts[1]
            counts[current], row[current] = int(parts[2]), 0
        elif parts[:1] == ["property"] and current is not None:
            if parts[1] == "list" and len(parts) == 5:   # count type + 3 indices at least
                row[current] += _PLY_SIZES.get(parts[2], 1) + 3 * _PLY_SIZES.get(parts[3], 4)
            elif len(parts) == 3:
                row[current] += _PLY_SIZES.get(parts[1], 4)
    nv, nf = counts.get("vertex"), counts.get("face")
    if not nv:
        raise MeshError("PLY declares no vertices")
    body = size - (end + len(b"end_header") + 1)
    if fmt == "ascii":
        need = sum(counts.values()) * 2          # a digit and a line break per row at least
        what = "rows"
    else:
        need = sum(counts[k] * row.get(k, 0) for k in counts)
        what = "bytes"
    if body < need:
        raise MeshError(f"PLY declares {nv} vertices and {nf or 0} faces, which need at "
                        f"least {need} {what}, but the file has {body} bytes after its header")
    return MeshInfo("ply", "ascii" if fmt == "ascii" else "binary", nv, nf)


def _obj(text: str) -> MeshInfo:
    nv = len(re.findall(r"^v\s", text, re.MULTILINE))
    nf = len(re.findall(r"^f\s", text, re.MULTILINE))
    if nv < 3 or nf < 1:
        raise MeshError(f"OBJ has {nv} vertices and {nf} faces: a mesh needs at least 3 "
                        "vertices ('v x y z' lines) and one face ('f i j k')")
    biggest = 0
    for face in re.findall(r"^f\s+(.*)$", text, re.MULTILINE):
        for tok in face.split("#")[0].split():
            try:
                v = int(tok.split("/")[0])
            except ValueError:
                raise MeshError(f"OBJ face index {tok!r} is not a number") from None
            if v == 0:
                raise MeshError("OBJ face index 0: indices start at 1")
            biggest = max(biggest, abs(v))
    if biggest > nv:
        raise MeshError(f"OBJ face refers to vertex {biggest}, but only {nv} are defined")
    return MeshInfo("obj", "ascii", nv, nf)


def _off(text: str) -> MeshInfo:
    tokens = text.split("\n", 2)
    if not tokens or not tokens[0].strip().upper().endswith("OFF"):
        raise MeshError("not an OFF file: the first line must be 'OFF'")
    rest = [ln for ln in text.splitlines()[1:] if ln.strip() and not ln.startswith("#")]
    counts = rest[0].split() if rest else []
    if len(counts) < 2 or not all(c.isdigit() for c in counts[:2]):
        raise MeshError("OFF header must give the vertex and face counts")
    nv, nf = int(counts[0]), int(counts[1])
    if len(rest) - 1 < nv + nf:
        raise MeshError(f"OFF declares {nv} vertices and {nf} faces but has only "
                        f"{len(rest) - 1} data lines")
    return MeshInfo("off", "ascii", nv, nf)
