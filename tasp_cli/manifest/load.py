"""Load manifests and problems: YAML with positions -> pydantic -> cross-reference checks.

Every error of a file is collected and reported together, each at file:line:column.
A problem validates its manifest too. Nothing here imports a planner, a simulator,
or any code named in a manifest.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from tasp_cli.errors import Diagnostic, InputError
from tasp_cli.manifest.common import SUPPORTED_VERSIONS
from tasp_cli.manifest.diagnose import diagnostics
from tasp_cli.manifest.model import Manifest
from tasp_cli.manifest.problem import Problem
from tasp_cli.manifest.yamlio import Document, load


class _FromFile:
    """Paths in a document are relative to the file that names them."""

    doc: Document

    @property
    def path(self) -> Path:
        return self.doc.path

    @property
    def base_dir(self) -> Path:
        return self.doc.path.parent

    def resolve(self, rel: str) -> Path:
        # realpath, not Path.resolve: a loop of links is reported by the checks, while
        # Path.resolve would raise RuntimeError here
        return Path(os.path.realpath(self.base_dir / rel))


@dataclass
class LoadedManifest(_FromFile):
    """A validated manifest with its source document (for locations) and folder."""

    model: Manifest
    doc: Document


@dataclass
class LoadedProblem(_FromFile):
    """A validated problem, its source document, and the manifest it names."""

    model: Problem
    doc: Document
    manifest: LoadedManifest


def document_kind(doc: Document) -> str:
    """'problem' if the file names a manifest, else 'manifest'."""
    if isinstance(doc.data, dict) and "manifest" in doc.data:
        return "problem"
    return "manifest"


def _version(doc: Document) -> list[Diagnostic]:
    data = doc.data
    if not isinstance(data, dict):
        return [Diagnostic(doc.location(()), "bad-type",
                           "expected a mapping at the top level, starting with 'tasp: 1'")]
    if "tasp" not in data:
        return [Diagnostic(doc.location(()), "missing-version",
                           "missing 'tasp: 1' (the format version) at the top level")]
    v = data["tasp"]
    if isinstance(v, bool) or v not in SUPPORTED_VERSIONS:
        return [Diagnostic(doc.location(("tasp",)), "bad-version",
                           f"unsupported format version {v!r}: this tasp reads version "
                           + ", ".join(str(s) for s in SUPPORTED_VERSIONS))]
    return []


def _validate(doc: Document, model: type[BaseModel]) -> Any:
    errs = _version(doc)
    if errs:
        raise InputError(errs)
    try:
        return model.model_validate(doc.data, context={"path": doc.path})
    except ValidationError as exc:
        raise InputError(sorted_diagnostics(diagnostics(exc, model, doc))) from None


def _doc(source: str | Path | Document) -> Document:
    return source if isinstance(source, Document) else load(source)


def load_manifest(path: str | Path | Document, *, check: bool = True) -> LoadedManifest:
    doc = _doc(path)
    if document_kind(doc) != "manifest":
        raise InputError([Diagnostic(doc.location(("manifest",), key=True), "wrong-kind",
                                     "this is a problem file, a manifest was expected")])
    loaded = LoadedManifest(_validate(doc, Manifest), doc)
    if check:
        from tasp_cli.manifest.check import check_manifest

        diags = check_manifest(loaded)
        if diags:
            raise InputError(sorted_diagnostics(diags))
    return loaded


def sorted_diagnostics(diags: list[Diagnostic]) -> list[Diagnostic]:
    """In file order, as an editor lists them; checks run in whatever order is simplest."""
    return sorted(diags, key=lambda d: (d.location.line, d.location.column) if d.location
                  else (0, 0))


def load_problem(path: str | Path | Document, *, check: bool = True) -> LoadedProblem:
    """Load a problem and the manifest it names; a broken manifest is reported first."""
    doc = _doc(path)
    if document_kind(doc) != "problem":
        raise InputError([Diagnostic(doc.location(()), "wrong-kind",
                                     "this is a manifest, a problem (with 'manifest:') was "
                                     "expected")])
    problem = _validate(doc, Problem)
    mpath = (doc.path.parent / problem.manifest)
    from tasp_cli.manifest.report import file_problem

    bad = file_problem("manifest", problem.manifest, doc.path.parent)
    if bad is not None:
        raise InputError([Diagnostic(doc.location(("manifest",)), *bad)])
    manifest = _manifest_of(doc, problem.manifest, mpath)
    loaded = LoadedProblem(problem, doc, manifest)
    if check:
        from tasp_cli.manifest.check_problem import check_problem

        diags = check_problem(loaded)
        if diags:
            raise InputError(sorted_diagnostics(diags))
    return loaded


#: Validated manifests by (resolved path, mtime, size): problems that share a manifest
#: (and a manifest given beside its problems) are parsed and checked once per run.
_MANIFESTS: dict[tuple[str, str, int, int], LoadedManifest] = {}


def _manifest_of(doc: Document, rel: str, mpath: Path) -> LoadedManifest:
    st = mpath.stat()
    # keyed by the path as reached too: a manifest reached through another folder (a
    # link) resolves its relative paths from there, and that folder may be gone later
    key = (os.path.abspath(mpath), os.path.realpath(mpath), st.st_mtime_ns, st.st_size)
    cached = _MANIFESTS.get(key)
    if cached is not None:
        return cached
    mdoc = load(mpath)
    if document_kind(mdoc) != "manifest":
        raise InputError([Diagnostic(doc.location(("manifest",)), "wrong-kind",
                                     f"'{rel}' is a problem, not a manifest")])
    manifest = load_manifest(mdoc, check=True)
    if len(_MANIFESTS) >= 16:
        _MANIFESTS.clear()
    _MANIFESTS[key] = manifest
    return manifest


def load_any(path: str | Path) -> LoadedManifest | LoadedProblem:
    """Load a manifest or a problem, whichever the file is."""
    doc = load(path)
    return load_problem(doc) if document_kind(doc) == "problem" else load_manifest(doc)
