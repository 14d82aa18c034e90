"""Turn pydantic validation errors into located, friendly diagnostics.

Why a type walker: pydantic's ``loc`` mixes data keys with union-branch labels
(``'PredicateSpec'``, ``'list[constrained-str]'``, a discriminator tag that may
equal a data key). Walking the loc through the model's annotations tells the two
apart, maps each error onto the YAML node it is about, and knows which keys were
expected where (for "did you mean"). Friendly messages are keyed on the error
*type*, never on pydantic's English wording.
"""

from __future__ import annotations

import types
import typing
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, ValidationError

from tasp_cli.errors import Diagnostic, did_you_mean
from tasp_cli.manifest.common import ENTRY_POINT_PATTERN, IDENT_PATTERN, REF_PATTERN
from tasp_cli.manifest.common import SKILL_NAME_PATTERN as SKILL_PATTERN
from tasp_cli.manifest.yamlio import Document


@dataclass
class _Walk:
    path: tuple[Any, ...]          # data path of the node the error is about
    branches: tuple[tuple[tuple[Any, ...], str], ...]  # (data path, union label) chosen
    parent_model: type[BaseModel] | None  # model whose field the last step named
    key_error: bool = False


def _unwrap(tp: Any) -> tuple[Any, dict[str, Any]]:
    """Strip Annotated layers; return the bare type and any Tag-named union members."""
    while typing.get_origin(tp) is typing.Annotated:
        tp = typing.get_args(tp)[0]
    return tp, {}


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


def _match_branch(members: list[Any], label: Any) -> Any | None:
    label = str(label)
    for m in members:
        if _tag_of(m) == label:
            return m
    for m in members:
        bare, _ = _unwrap(m)
        name = getattr(bare, "__name__", "")
        if isinstance(bare, type) and issubclass(bare, BaseModel) and name in label:
            return m
    kinds = {"list[": list, "tuple[": tuple, "dict[": dict}
    for prefix, kind in kinds.items():
        if prefix in label:
            for m in members:
                if typing.get_origin(_unwrap(m)[0]) is kind:
                    return m
    for m in members:
        if _unwrap(m)[0] in (str, int, float, bool) and ("str" in label or label in
                                                        ("int", "float", "bool")):
            return m
    return None


def walk(model: type[BaseModel], loc: tuple[Any, ...], data: Any) -> _Walk:
    tp: Any = model
    path: list[Any] = []
    branches: list[tuple[tuple[Any, ...], str]] = []
    parent: type[BaseModel] | None = None
    node = data
    key_error = False
    for elem in loc:
        tp, _ = _unwrap(tp)
        members = _members(tp) if _is_union(tp) else []
        if len(members) == 1:
            tp, _ = _unwrap(members[0])
            members = []
        if members:
            chosen = _match_branch(members, elem)
            if chosen is not None:
                branches.append((tuple(path), str(elem)))
                tp = chosen
                continue
            tp = members[0]
            tp, _ = _unwrap(tp)
        if elem == "[key]":
            key_error = True
            continue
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
                if args and isinstance(elem, int) and elem < len(args) and args[-1] is not ...:
                    tp = args[elem]
                else:
                    tp = args[0] if args else Any
            elif isinstance(tp, str) or tp is Any:
                tp = Any
            elif isinstance(tp, type) and not issubclass(tp, BaseModel):
                # a function-after label or similar on a plain type: not a data step
                if not _has(node, elem):
                    continue
        if _has(node, elem):
            node = node[elem]
            path.append(elem)
        else:
            # the key is missing from the data (a 'missing' error): point at its parent
            path.append(elem)
            node = None
    return _Walk(tuple(path), tuple(branches), parent, key_error)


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


_PATTERN_TEXT = {
    IDENT_PATTERN: "is not a PDDL-safe name: use lower case letters, digits, '_' and '-', "
                   "starting with a letter",
    SKILL_PATTERN: "is not a valid skill name: use letters, digits, '_' and '-', starting "
                   "with a letter",
    REF_PATTERN: "is not a valid reference: use ?param or an object name (lower case "
                 "letters, digits, '_' and '-')",
    ENTRY_POINT_PATTERN: "is not an entry point of the form 'package.module:callable'",
}


def _describe(value: Any) -> str:
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if value is None:
        return "nothing (null)"
    return repr(value)


def _message(err: dict[str, Any], w: _Walk, doc: Document) -> tuple[str, str]:
    """(code, message) for one pydantic error."""
    kind = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    last = w.path[-1] if w.path else None
    if kind == "extra_forbidden":
        known = field_names(w.parent_model) if w.parent_model else []
        return "unknown-key", f"unknown key '{last}'{did_you_mean(str(last), known)}"
    if kind == "missing":
        return "missing-key", f"missing required key '{last}'"
    if kind == "string_pattern_mismatch":
        text = _PATTERN_TEXT.get(ctx.get("pattern", ""), f"does not match {ctx.get('pattern')}")
        return "bad-name", f"{_describe(value)} {text}"
    if kind == "literal_error":
        expected = ctx.get("expected", "")
        options = [o.strip().strip("'") for o in expected.replace(" or ", ",").split(",")]
        return "bad-value", (f"{_describe(value)} is not one of {expected}"
                             f"{did_you_mean(str(value), options)}")
    if kind in ("float_parsing", "float_type", "int_parsing", "int_type", "int_from_float"):
        want = "an integer" if kind.startswith("int") else "a number"
        return "bad-type", f"expected {want}, got {_describe(value)}"
    if kind in ("bool_parsing", "bool_type"):
        return "bad-type", f"expected true or false, got {_describe(value)}"
    if kind in ("string_type",):
        return "bad-type", f"expected a string, got {_describe(value)}"
    if kind in ("model_type", "dict_type", "model_attributes_type"):
        return "bad-type", f"expected a mapping, got {_describe(value)}"
    if kind in ("list_type", "tuple_type"):
        return "bad-type", f"expected a list, got {_describe(value)}"
    if kind in ("too_short", "too_long"):
        n = ctx.get("actual_length")
        if "min_length" in ctx and kind == "too_short":
            return "bad-length", f"expected at least {ctx['min_length']} item(s), got {n}"
        if "max_length" in ctx and kind == "too_long":
            return "bad-length", f"expected at most {ctx['max_length']} item(s), got {n}"
        return "bad-length", err["msg"]
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        return "out-of-range", f"{_describe(value)}: {err['msg'].lower()}"
    if kind == "literal_syntax":
        return "literal-syntax", ctx.get("msg", err["msg"])
    if kind == "value_error":
        msg = err["msg"]
        return "invalid", msg.removeprefix("Value error, ")
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        return "bad-value", err["msg"]
    return kind.replace("_", "-"), err["msg"]


def diagnostics(exc: ValidationError, model: type[BaseModel], doc: Document) -> list[Diagnostic]:
    """Located diagnostics for every error, keeping only the union branch that fits best."""
    walked = [(err, walk(model, tuple(err["loc"]), doc.data)) for err in exc.errors()]
    walked = _prune_branches(walked)
    out: list[Diagnostic] = []
    seen: set[tuple[Any, ...]] = set()
    split_lists: set[tuple[Any, ...]] = set()
    for err, w in walked:
        code, message = _message(err, w, doc)
        if err["type"] == "literal_syntax" and _split_by_flow_list(doc, w.path):
            if w.path[:-1] in split_lists:
                continue
            split_lists.add(w.path[:-1])
            code = "flow-list-split"
            message = ("a literal with several arguments was split at its commas: YAML splits "
                       "a [flow, list] at every comma; quote the literal ('on(?o, ?s)') or "
                       "write the list one item per line")
        present = _present(doc, w.path)
        if err["type"] == "extra_forbidden" or w.key_error:
            loc = doc.location(w.path, key=True)
        elif err["type"] == "missing" or not present:
            loc = doc.location(w.path[:-1], key=True) if w.path else doc.location(())
            where = ".".join(str(p) for p in w.path[:-1])
            if where:
                message += f" in '{where}'"
        else:
            offset = int((err.get("ctx") or {}).get("offset", 0) or 0)
            loc = doc.location(w.path, offset=offset)
        dedup = (loc.line, loc.column, code, message)
        if dedup in seen:
            continue
        seen.add(dedup)
        out.append(Diagnostic(loc, code, message))
    return out


def _split_by_flow_list(doc: Document, path: tuple[Any, ...]) -> bool:
    value = doc.get(path)
    return (bool(path) and path[:-1] in doc.flow_lists and isinstance(value, str)
            and value.count("(") != value.count(")"))


def _present(doc: Document, path: tuple[Any, ...]) -> bool:
    return path in doc.positions


def _prune_branches(walked: list[tuple[dict[str, Any], _Walk]]) -> list[tuple[dict[str, Any],
                                                                              _Walk]]:
    """At each union point keep the errors of the branch that matched the data deepest."""
    changed = True
    while changed:
        changed = False
        groups: dict[tuple[Any, ...], dict[str, list[int]]] = {}
        for i, (_, w) in enumerate(walked):
            for point, label in w.branches:
                groups.setdefault(point, {}).setdefault(label, []).append(i)
        for _point, by_label in groups.items():
            if len(by_label) < 2:
                continue

            def score(idx: list[int]) -> tuple[int, int]:
                depth = max(len(walked[i][1].path) for i in idx)
                return (depth, -len(idx))

            best = max(by_label.values(), key=score)
            drop = {i for idxs in by_label.values() if idxs is not best for i in idxs}
            if drop:
                walked = [x for i, x in enumerate(walked) if i not in drop]
                changed = True
                break
    return walked
