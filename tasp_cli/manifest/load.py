"""Load manifests and problems: YAML with positions -> pydantic -> cross-reference checks.

Every error of a file is collected and reported together, each at file:line:column.
A problem validates its manifest too. Nothing here imports a planner, a simulator,
or any code named in a manifest.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from tasp_cli.errors import Diagnostic, InputError
from tasp_cli.manifest.common import SUPPORTED_VERSIONS
from tasp_cli.manifest.diagnose import diagnostics
from tasp_cli.manifest.model import Manifest
from tasp_cli.manifest.partial import Partial, validate_parts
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
    """A validated manifest with its source document (for locations) and folder;
    ``warnings`` are findings that leave it valid (severity "warning")."""

    model: Manifest
    doc: Document
    warnings: list[Diagnostic] = field(default_factory=list)


@dataclass
class LoadedProblem(_FromFile):
    """A validated problem, its source document, and the manifest it names;
    ``warnings`` are the problem file's own (its manifest keeps its own)."""

    model: Problem
    doc: Document
    manifest: LoadedManifest
    warnings: list[Diagnostic] = field(default_factory=list)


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


def _validate(doc: Document, model: type[BaseModel]) -> Partial:
    """The model, or the model of the parts that parsed beside the schema errors."""
    errs = _version(doc)
    if errs:
        raise InputError(errs)
    try:
        return Partial(model.model_validate(doc.data, context={"path": doc.path}))
    except ValidationError as exc:
        diags = sorted_diagnostics(diagnostics(exc, model, doc))
        return validate_parts(doc, model, exc, diags)


def validate_document(doc: Document, model: type[BaseModel]) -> Any:
    """Check the format version, then validate ``doc`` against ``model`` with located
    errors: the one way every tasp document kind (a batch spec too) is read. Any schema
    error is raised: a document other than a manifest or problem has no cross-reference
    checks for a partial model to feed."""
    part = _validate(doc, model)
    if part.model is None or part.errors:
        raise InputError(sorted_diagnostics(part.errors))
    return part.model


def _doc(source: str | Path | Document) -> Document:
    return source if isinstance(source, Document) else load(source)


def load_manifest(path: str | Path | Document, *, check: bool = True) -> LoadedManifest:
    doc = _doc(path)
    if document_kind(doc) != "manifest":
        raise InputError([Diagnostic(doc.location(("manifest",), key=True), "wrong-kind",
                                     "this is a problem file, a manifest was expected")])
    part = _validate(doc, Manifest)
    if part.model is None:
        raise InputError(sorted_diagnostics([*part.errors, *doc.warnings]))
    loaded = LoadedManifest(part.model, doc)
    diags = list(part.errors)
    if check:
        from tasp_cli.manifest.check import check_manifest

        diags += part.keep(check_manifest(loaded))
    return _finish(loaded, doc, diags)


_Loaded = TypeVar("_Loaded", "LoadedManifest", "LoadedProblem")


def _finish(loaded: _Loaded, doc: Document, diags: list[Diagnostic]) -> _Loaded:
    """Raise the errors (with the warnings beside them), or keep the warnings."""
    warnings = [d for d in [*doc.warnings, *diags] if d.severity == "warning"]
    errors = [d for d in diags if d.severity != "warning"]
    if errors:
        raise InputError(sorted_diagnostics(errors + warnings))
    loaded.warnings = sorted_diagnostics(warnings)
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
    part = _validate(doc, Problem)
    if part.model is None:
        raise InputError(sorted_diagnostics([*part.errors, *doc.warnings]))
    problem = part.model
    mpath = (doc.path.parent / problem.manifest)
    from tasp_cli.manifest.report import file_problem

    bad = file_problem("manifest", problem.manifest, doc.path.parent)
    if bad is not None:
        raise InputError([Diagnostic(doc.location(("manifest",)), *bad)])
    manifest = _manifest_of(doc, problem.manifest, mpath)
    loaded = LoadedProblem(problem, doc, manifest)
    diags = list(part.errors)
    if check:
        from tasp_cli.manifest.check_problem import check_problem

        diags += part.keep(check_problem(loaded))
    return _finish(loaded, doc, diags)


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
