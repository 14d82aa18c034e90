"""Turn pydantic validation errors into located, friendly diagnostics.

Why a type walker: pydantic's ``loc`` mixes data keys with union-branch labels
(``'PredicateSpec'``, ``'list[constrained-str]'``, a discriminator tag that may
equal a data key). Walking the loc through the model's annotations tells the two
apart, maps each error onto the YAML node it is about, and knows which keys were
expected where (for "did you mean"). Friendly messages are keyed on the error
*type*, never on pydantic's English wording (see ``messages.py``).
"""

from __future__ import annotations

import types
import typing
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, ValidationError

from tasp_cli.errors import Diagnostic, Location
from tasp_cli.manifest.messages import closest, message_for
from tasp_cli.manifest.yamlio import Document


@dataclass
class Walk:
    """Where one pydantic error points in the data, and what the types said on the way."""

    path: tuple[Any, ...]          # data path of the node the error is about
    branches: tuple[tuple[tuple[Any, ...], str, str], ...]  # (data path, label, kind) chosen
    parent_model: type[BaseModel] | None  # model whose field the last step named
    key_error: bool = False
    arity: int | None = None       # length of the fixed tuple the last step entered


def _unwrap(tp: Any) -> Any:
    """Strip Annotated layers."""
    while typing.get_origin(tp) is typing.Annotated:
        tp = typing.get_args(tp)[0]
    return tp


def _is_union(tp: Any) -> bool:
    return typing.get_origin(tp) in (typing.Union, types.UnionType)


def _members(tp: Any) -> list[Any]:
    return [a for a in typing.get_args(tp) if a is not type(None)]


def _tag_of(member: Any) -> str | None:
    if typing.get_origin(member) is typing.Annotated:
        for meta in typing.get_args(member)[1:]:
            tag = getattr(meta, "tag", None)
            if isinstance(tag, str):
                return tag
    return None


def _kind(tp: Any) -> str:
    """'mapping', 'list' or 'scalar': the shape of data a type accepts."""
    bare = _unwrap(tp)
    if _is_union(bare):
        kinds = {_kind(m) for m in _members(bare)}
        return kinds.pop() if len(kinds) == 1 else "any"
    if isinstance(bare, type) and issubclass(bare, BaseModel):
        return "mapping"
    origin = typing.get_origin(bare)
    if origin is dict:
        return "mapping"
    if origin in (list, tuple):
        return "list"
    return "scalar"


def data_kind(value: Any) -> str:
    if isinstance(value, dict):
        return "mapping"
    if isinstance(value, list):
        return "list"
    return "scalar"


def _match_branch(members: list[Any], label: Any) -> Any | None:
    label = str(label)
    for m in members:
        if _tag_of(m) == label:
            return m
    kinds = {"list[": list, "tuple[": tuple, "dict[": dict}

    def container(matches: Any) -> Any | None:
        for prefix, kind in kinds.items():
            if matches(prefix):
                for m in members:
                    if typing.get_origin(_unwrap(m)) is kind:
                        return m
        return None

    found = container(label.startswith)  # 'list[TipTarget]' is the list, not the model
    if found is not None:
        return found
    for m in members:
        bare = _unwrap(m)
        name = getattr(bare, "__name__", "")
        if isinstance(bare, type) and issubclass(bare, BaseModel) and name in label:
            return m
    found = container(lambda prefix: prefix in label)  # 'function-after[..., tuple[...]]'
    if found is not None:
        return found
    for m in members:
        if _unwrap(m) in (str, int, float, bool) and ("str" in label or label in
                                                     ("int", "float", "bool")):
            return m
    return None


def walk(model: type[BaseModel], loc: tuple[Any, ...], data: Any) -> Walk:
    """Follow ``loc`` through the annotations of ``model`` and through ``data`` together."""
    tp: Any = model
    path: list[Any] = []
    branches: list[tuple[tuple[Any, ...], str, str]] = []
    parent: type[BaseModel] | None = None
    node = data
    key_error = False
    arity: int | None = None
    for elem in loc:
        tp = _unwrap(tp)
        members = _members(tp) if _is_union(tp) else []
        if len(members) == 1:
            tp = _unwrap(members[0])
            members = []
        if members:
            chosen = _match_branch(members, elem)
            if chosen is not None:
                branches.append((tuple(path), str(elem), _kind(chosen)))
                tp = chosen
                continue
            tp = _unwrap(members[0])
        if elem == "[key]":
            key_error = True
            continue
        arity = None
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            parent = tp
            field = _field(tp, str(elem))
            tp = field.annotation if field is not None else Any
        else:
            origin = typing.get_origin(tp)
            args = typing.get_args(tp)
            if origin is dict:
                tp = args[1] if len(args) == 2 else Any
            elif origin is list:
                tp = args[0] if args else Any
            elif origin is tuple:
                if args and args[-1] is not ...:
                    arity = len(args)
                    tp = args[elem] if isinstance(elem, int) and elem < len(args) else Any
                else:
                    tp = args[0] if args else Any
            elif isinstance(tp, type) and not issubclass(tp, BaseModel) and not _has(node, elem):
                continue  # a function-after label or similar on a plain type: not a data step
            else:
                tp = Any
        node = node[elem] if _has(node, elem) else None  # None: a 'missing' key
        path.append(elem)
    return Walk(tuple(path), tuple(branches), parent, key_error, arity)


def _has(node: Any, elem: Any) -> bool:
    if isinstance(node, dict):
        return elem in node
    if isinstance(node, list):
        return isinstance(elem, int) and 0 <= elem < len(node)
    return False


def _field(model: type[BaseModel], name: str) -> Any:
    for fname, info in model.model_fields.items():
        if info.alias == name or (info.alias is None and fname == name):
            return info
    return None


def field_names(model: type[BaseModel]) -> list[str]:
    return [info.alias or name for name, info in model.model_fields.items()]


def diagnostics(exc: ValidationError, model: type[BaseModel], doc: Document) -> list[Diagnostic]:
    """Located diagnostics for every error, keeping only the union branch that fits best."""
    walked = [(err, walk(model, tuple(err["loc"]), doc.data)) for err in exc.errors()]
    walked = _prune_branches(walked, doc)
    # An unknown key whose closest known key is missing: one error ("did you mean"), not two.
    suggested: set[tuple[Any, ...]] = set()
    for err, w in walked:
        if err["type"] == "extra_forbidden" and w.parent_model and w.path:
            best = closest(str(w.path[-1]), field_names(w.parent_model))
            if best:
                suggested.add((*w.path[:-1], best))
    splits = _flow_splits(doc)
    out: list[Diagnostic] = []
    seen: set[tuple[Any, ...]] = set()
    for err, w in walked:
        if err["type"] == "missing" and w.path in suggested:
            continue
        code, message, at = message_for(err, w, doc, field_names)
        split = splits.get(w.path) if err["type"] == "literal_syntax" else None
        if split is not None:
            first, joined = split
            code = "flow-list-split"
            message = (f"'{joined}' was split at its commas: YAML reads [a, b] as one item per "
                       f"comma; quote the literal (['{joined}']) or write one item per line")
            loc = doc.location(first)
        else:
            loc, suffix = _locate(err, w, doc, at)
            message += suffix
        dedup = (loc.line, loc.column, code, message)
        if dedup in seen:
            continue
        seen.add(dedup)
        out.append(Diagnostic(loc, code, message))
    return out


def _locate(err: dict[str, Any], w: Walk, doc: Document,
            at: str | None) -> tuple[Location, str]:
    """Where a diagnostic points, and a suffix naming the mapping that misses a key."""
    if err["type"] == "extra_forbidden" or w.key_error:
        return doc.location(w.path, key=True), ""
    if at is not None and (*w.path, at) in doc.positions:
        return doc.location((*w.path, at), key=True), ""
    if w.path in doc.positions:
        offset = int((err.get("ctx") or {}).get("offset", 0) or 0)
        return doc.location(w.path, offset=offset), ""
    parent = w.path[:-1]
    if err["type"] == "missing" and w.arity is None:  # a missing key: at its mapping
        where = ".".join(str(p) for p in parent)
        return doc.location(parent, key=True), f" in '{where}'" if where else ""
    return doc.location(parent), ""  # a short tuple, or a step that is not data


def _flow_splits(doc: Document) -> dict[tuple[Any, ...], tuple[tuple[Any, ...], str]]:
    """Literals that a [flow, list] split at their commas: each piece -> (first piece, joined).

    Why from the data, not the error: the first piece ('on($o') and the next ('$s)')
    fail with different syntax errors; only the unquoted neighbours that balance the
    parentheses together show that one literal was cut in two.
    """
    out: dict[tuple[Any, ...], tuple[tuple[Any, ...], str]] = {}
    for lpath in doc.flow_lists:
        items = doc.get(lpath)
        if not isinstance(items, list):
            continue
        i = 0
        while i < len(items):
            j = _balance(doc, lpath, items, i)
            if j is None:
                i += 1
                continue
            joined = ", ".join(str(items[k]).strip() for k in range(i, j + 1))
            for k in range(i, j + 1):
                out[(*lpath, k)] = ((*lpath, i), joined)
            i = j + 1
    return out


def _balance(doc: Document, lpath: tuple[Any, ...], items: list[Any], i: int) -> int | None:
    def plain(k: int) -> bool:
        return isinstance(items[k], str) and (*lpath, k) not in doc.quoted

    if not plain(i) or items[i].count("(") <= items[i].count(")"):
        return None
    depth = items[i].count("(") - items[i].count(")")
    for j in range(i + 1, len(items)):
        if not plain(j):
            return None
        depth += items[j].count("(") - items[j].count(")")
        if depth <= 0:
            return j if depth == 0 else None
    return None


def _prune_branches(walked: list[tuple[dict[str, Any], Walk]],
                    doc: Document) -> list[tuple[dict[str, Any], Walk]]:
    """At each union point keep the errors of the branch that fits the data best.

    Best: the branch that accepts the data's kind (a mapping is never meant as the
    list form), then the one whose errors go deepest, then the one with fewer errors.
    """
    changed = True
    while changed:
        changed = False
        groups: dict[tuple[Any, ...], dict[str, list[int]]] = {}
        kinds: dict[tuple[tuple[Any, ...], str], str] = {}
        for i, (_, w) in enumerate(walked):
            for point, label, kind in w.branches:
                groups.setdefault(point, {}).setdefault(label, []).append(i)
                kinds[(point, label)] = kind
        for point, by_label in groups.items():
            if len(by_label) < 2:
                continue
            have = data_kind(doc.get(point))
            scores = {label: (int(kinds[(point, label)] in (have, "any")),
                              max(len(walked[i][1].path) for i in idx), -len(idx))
                      for label, idx in by_label.items()}
            best = max(scores, key=lambda label: scores[label])
            drop = {i for label, idxs in by_label.items() if label != best for i in idxs}
            if drop:
                shallow = all(len(walked[i][1].path) == len(point) for i in drop | set(
                    by_label[best]))
                if not scores[best][0] and shallow:  # no branch takes this kind of value
                    err, w = walked[by_label[best][0]]
                    wanted = sorted({_want(kinds[(point, label)], label) for label in by_label})
                    walked[by_label[best][0]] = ({**err, "type": "union_kind",
                                                  "ctx": {"wanted": wanted}}, w)
                walked = [x for i, x in enumerate(walked) if i not in drop]
                changed = True
                break
    return walked


def _want(kind: str, label: str) -> str:
    """What a union branch accepts, in words: 'a mapping', 'a list', 'a string'..."""
    if kind == "scalar":
        return ("a string" if "str" in label else "true or false" if label == "bool"
                else "a number" if label in ("int", "float") else "a single value")
    return {"mapping": "a mapping", "list": "a list"}.get(kind, "a value")
