"""Schema errors and cross-reference errors of a file in one run.

Why: a file with a misspelt key in one skill and an unknown type in another should show
both, not the first only to reveal the second after a fix. pydantic rejects the whole
document on any error, so the entries that failed are set aside (a named entry of a
mapping such as ``skills: {Pick: ...}``, or an optional top-level key) and the rest is
validated again; the cross-reference checks then run on what parsed. Their findings
inside a set-aside entry, or naming one ('unknown skill Pick' when Pick was set aside),
are dropped: the schema error already speaks for it.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass, field
from typing import Any

from pydantic import BaseModel, ValidationError

from tasp_cli.errors import Diagnostic
from tasp_cli.manifest.yamlio import Document

#: Rounds of setting entries aside before giving up on a partial model.
ROUNDS = 6


@dataclass
class Partial:
    """A validated model (of the whole file, or of the parts that parsed) and the schema
    errors; ``model`` is None when too little parsed to cross-check anything."""

    model: Any
    errors: list[Diagnostic] = field(default_factory=list)
    names: set[str] = field(default_factory=set)           # entries set aside
    spans: list[tuple[int, float]] = field(default_factory=list)   # their lines

    def keep(self, diags: list[Diagnostic]) -> list[Diagnostic]:
        """Cross-reference findings that do not concern a set-aside entry."""
        def concerns(d: Diagnostic) -> bool:
            line = d.location.line if d.location else 0
            if any(a <= line < b for a, b in self.spans):
                return True
            return d.code == "unknown-name" and any(f"'{n}'" in d.message for n in self.names)

        return [d for d in diags if not concerns(d)]


def validate_parts(doc: Document, model: type[BaseModel], exc: ValidationError,
                   errors: list[Diagnostic]) -> Partial:
    data = dict(doc.data)
    if _misspelt_section(model, data, exc):
        return Partial(None, errors)
    aside: list[tuple[str, ...]] = []
    for _ in range(ROUNDS):
        paths = {_entry(model, data, tuple(e["loc"])) for e in exc.errors()}
        if None in paths:
            return Partial(None, errors)
        for path in sorted(p for p in paths if p is not None):
            _drop(data, path)
            aside.append(path)
        try:
            parsed = model.model_validate(data, context={"path": doc.path})
        except ValidationError as again:
            exc = again
            continue
        return Partial(parsed, errors, {p[-1] for p in aside if len(p) == 2},
                       [_span(doc, p) for p in aside])
    return Partial(None, errors)


def _misspelt_section(model: type[BaseModel], data: dict[str, Any],
                      exc: ValidationError) -> bool:
    """An unknown top-level key that is a typo of an absent section ('typse' for 'types'):
    without that section every cross-reference into it would fail, one error per use."""
    from tasp_cli.errors import ranked

    fields = [k for k in model.model_fields if k not in data]
    return any(e["type"] == "extra_forbidden" and len(e["loc"]) == 1
               and ranked(str(e["loc"][0]), fields) for e in exc.errors())


def _entry(model: type[BaseModel], data: dict[str, Any], loc: tuple[Any, ...]
           ) -> tuple[str, ...] | None:
    """What to set aside for an error at ``loc``: a named entry of a top-level mapping,
    or an optional top-level key; None when the error is in a required part."""
    if not loc or not isinstance(loc[0], str) or loc[0] not in model.model_fields:
        return (loc[0],) if loc and loc[0] in data and loc[0] not in _required(model) \
            else None
    key = loc[0]
    spec = model.model_fields[key]
    is_map = typing.get_origin(spec.annotation) is dict
    if is_map and len(loc) >= 2 and isinstance(data.get(key), dict) and loc[1] in data[key]:
        return (key, str(loc[1]))
    return None if spec.is_required() else (key,)


def _required(model: type[BaseModel]) -> set[str]:
    return {k for k, f in model.model_fields.items() if f.is_required()}


def _drop(data: dict[str, Any], path: tuple[str, ...]) -> None:
    if len(path) == 1:
        data.pop(path[0], None)
    elif isinstance(data.get(path[0]), dict):
        data[path[0]] = {k: v for k, v in data[path[0]].items() if k != path[1]}


def _span(doc: Document, path: tuple[str, ...]) -> tuple[int, float]:
    """The lines of ``path``'s entry: from its key to the next key at its level or above."""
    start = doc.location(path, key=True).line
    after: list[int] = []
    top = doc.data if isinstance(doc.data, dict) else {}
    for k in top:
        after.append(doc.location((k,), key=True).line)
    if len(path) == 2 and isinstance(top.get(path[0]), dict):
        for k in top[path[0]]:
            after.append(doc.location((path[0], k), key=True).line)
    later = [x for x in after if x > start]
    return start, (min(later) if later else float("inf"))
