"""What every cross-reference check shares: a located reporter and a few message helpers.

Why one home: the manifest checks, the problem checks and the frame checks all
report at ``file:line:column`` with the same "did you mean" wording, the same
joint-limit text and the same missing-file hint.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from tasp_cli.errors import Diagnostic
from tasp_cli.manifest.files import is_dir, is_file, what_is
from tasp_cli.manifest.literals import Lit
from tasp_cli.manifest.messages import closest, declared
from tasp_cli.manifest.urdf import UrdfInfo
from tasp_cli.manifest.yamlio import Document


class Reporter:
    """Collects diagnostics located in one document."""

    def __init__(self, doc: Document) -> None:
        self.doc = doc
        self.items: list[Diagnostic] = []

    def error(self, path: Iterable[Any], code: str, message: str, *, key: bool = False,
              offset: int = 0) -> None:
        self.items.append(Diagnostic(self.doc.location(tuple(path), key=key, offset=offset),
                                     code, message))

    def warn(self, path: Iterable[Any], code: str, message: str, *, key: bool = False,
             offset: int = 0) -> None:
        """A finding that leaves the file valid: ``tasp validate`` shows it, exit 0."""
        self.items.append(Diagnostic(self.doc.location(tuple(path), key=key, offset=offset),
                                     code, message, severity="warning"))

    def unknown(self, path: Iterable[Any], what: str, name: str, known: Iterable[str],
                *, key: bool = False, offset: int = 0, suffix: str = "") -> None:
        self.error(path, "unknown-name", f"unknown {what} '{name}'{suffix}"
                   f"{declared(name, known)}", key=key, offset=offset)

    def line_of(self, path: Sequence[Any]) -> int:
        return self.doc.location(tuple(path), key=True).line


def literal_offset(doc: Document, path: tuple[Any, ...], lit: Lit, arg: int | None) -> int:
    """Column offset of the predicate (arg None) or of argument ``arg`` inside the string."""
    text = doc.get(path)
    if not isinstance(text, str):
        return 0
    if arg is None:
        return max(text.find(lit.predicate), 0)
    start = text.find("(")
    for i, a in enumerate(lit.args):
        start = text.find(a, start + 1)
        if i == arg:
            return max(start, 0)
    return 0


def file_problem(what: str, rel: str, base: Path) -> tuple[str, str] | None:
    """(code, message) when ``base/rel`` is not a usable regular file, else None: it says
    what the path is (a directory, a FIFO, a device, a loop of links, outside the bundle
    being read) rather than "not found", and offers a did-you-mean only when it is
    missing."""
    bad = what_is(base / rel)
    if bad is None:
        return None
    code, words = bad
    if code == "file-not-found" and not words:
        return code, missing_file(what, rel, base)
    return code, f"{what} '{rel}' {words}"


def missing_file(what: str, rel: str, base: Path) -> str:
    """"URDF file 'x' not found (did you mean 'y'?)", suggesting a file beside the target.

    The hint keeps the user's folder prefix, so it can be pasted back as written.
    """
    target = base / rel
    folder = target.parent
    near: list[str] = []
    if is_dir(folder):
        try:
            near = sorted(p.name for p in folder.iterdir() if is_file(p))
        except OSError:
            near = []
    prefix = rel[: len(rel) - len(target.name)]
    best = closest(target.name, near)
    hint = ""
    if best:
        hint = f" (did you mean '{prefix}{best}'?)"
    elif not is_dir(folder):
        hint = f" (there is no folder '{prefix.rstrip('/')}')"
    return f"{what} '{rel}' not found{hint}"


def check_limits(r: Reporter, path: tuple[Any, ...], joints: Sequence[str],
                 values: Sequence[float], urdf: UrdfInfo | None, *, context: str = "") -> None:
    """Each value within its URDF joint's limits (continuous joints have none)."""
    if urdf is None:
        return
    for i, (name, v) in enumerate(zip(joints, values, strict=False)):
        j = urdf.joints.get(name)
        if j and j.movable and not (j.lower - 1e-6 <= v <= j.upper + 1e-6):
            r.error((*path, i), "out-of-limits", f"{v:g} is outside the limits of joint "
                    f"'{name}' [{j.lower:g}, {j.upper:g}]{context}")
