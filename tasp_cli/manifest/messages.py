"""Friendly messages: one per pydantic error type, and "did you mean" for unknown names.

Why keyed on the error type: pydantic's English wording changes between releases
and speaks of Python ("Input should be a valid list"); users read YAML. Codes are
stable and documented in docs/manifest.md; messages are for people.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from tasp_cli.errors import did_you_mean as _base_did_you_mean
from tasp_cli.errors import ranked
from tasp_cli.manifest.common import (
    ENTRY_POINT_PATTERN,
    IDENT_PATTERN,
    MAX_EXTENT,
    MAX_MASS,
    REF_PATTERN,
    old_param_message,
)
from tasp_cli.manifest.common import SKILL_NAME_PATTERN as SKILL_PATTERN
from tasp_cli.manifest.yamlio import Document

_PATTERN_TEXT = {
    IDENT_PATTERN: "is not a PDDL-safe name: use lower case letters, digits, '_' and '-', "
                   "starting with a letter",
    SKILL_PATTERN: "is not a valid skill name: use letters, digits, '_' and '-', starting "
                   "with a letter",
    REF_PATTERN: "is not a valid reference: use $param or an object name (lower case "
                 "letters, digits, '_' and '-')",
    ENTRY_POINT_PATTERN: "is not an entry point of the form 'package.module:callable'",
}


def plural(n: int, word: str) -> str:
    """'1 value', '2 values'."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def closest(name: str, candidates: Iterable[Any]) -> str | None:
    """The candidate ``name`` was most likely meant to be, or None."""
    close = ranked(name, candidates)
    return close[0] if close else None


#: When nothing is close, up to this many declared names are listed in full.
LISTED = 12


def did_you_mean(name: str, candidates: Iterable[Any], *, known: int = 6,
                 listing: str = "expected") -> str:
    """' (did you mean 'x'?)', else the names that would do (up to ``known``), else ''.

    ``listing`` introduces the list: "expected" for keys and enumerations, "declared"
    for names the user's files define (the whole list, shortened past ``LISTED``).
    """
    pool = sorted({str(c) for c in candidates})
    hint = _base_did_you_mean(name, pool)
    if hint or not known:
        return hint
    if not pool:
        return " (none are declared)" if listing == "declared" else ""
    if len(pool) <= known:
        return f" ({listing}: " + ", ".join(f"'{c}'" for c in pool) + ")"
    return ""


def declared(name: str, candidates: Iterable[Any]) -> str:
    """did_you_mean for a name the user's files declare: suggest, else list them all."""
    pool = sorted({str(c) for c in candidates})
    if len(pool) <= LISTED:
        return did_you_mean(name, pool, known=LISTED, listing="declared")
    hint = did_you_mean(name, pool, known=0)
    shown = ", ".join(f"'{c}'" for c in pool[:LISTED])
    return hint or f" (declared: {shown} and {len(pool) - LISTED} more)"


def describe(value: Any) -> str:
    """How a YAML value reads to a person: 'thick', a mapping, a list of 2..."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {plural(len(value), 'item')}"
    if value is None:
        return "nothing (null)"
    return repr(value)


_BOUNDS = {"gt": "greater than", "ge": "at least", "lt": "less than", "le": "at most"}
#: Errors raised by our own validators, whose message is already written for people.
_OWN_CODES = {"literal_syntax": "literal-syntax", "literal_type": "literal-type",
              "model_rule": "invalid"}


#: Type errors, keyed on pydantic's type, and what was expected instead.
_WANTED = {"float_parsing": "a number", "float_type": "a number",
           "int_parsing": "an integer", "int_type": "an integer",
           "int_from_float": "an integer",
           "bool_parsing": "true or false", "bool_type": "true or false",
           "string_type": "a string",
           "model_type": "a mapping", "dict_type": "a mapping",
           "model_attributes_type": "a mapping",
           "list_type": "a list", "tuple_type": "a list"}

Message = tuple[str, str, str | None]


def message_for(err: dict[str, Any], w: Any, doc: Document,
                field_names: Callable[[Any], list[str]]) -> tuple[str, str, str | None]:
    """(code, message, key to point at or None) for one pydantic error."""
    kind = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    if kind in _WANTED:
        return "bad-type", f"expected {_WANTED[kind]}, got {describe(value)}", None
    return (_key_message(kind, w, doc, field_names)
            or _name_message(kind, ctx, value)
            or _choice_message(kind, ctx, value)
            or _value_message(err, kind, ctx, value))


def _key_message(kind: str, w: Any, doc: Document,
                 field_names: Callable[[Any], list[str]]) -> Message | None:
    """An unknown key (with the keys that would do) or a missing one (a missing item
    of a fixed-length list is a length error)."""
    last = w.path[-1] if w.path else None
    if kind == "extra_forbidden":
        known = field_names(w.parent_model) if w.parent_model else []
        return "unknown-key", f"unknown key '{last}'{did_you_mean(str(last), known)}", None
    if kind == "missing":
        if isinstance(last, int) and w.arity is not None:
            have = doc.get(w.path[:-1])
            n = len(have) if isinstance(have, list) else 0
            return "bad-length", f"expected {w.arity} values, got {n}", None
        return "missing-key", f"missing required key '{last}'", None
    return None


def _name_message(kind: str, ctx: dict[str, Any], value: Any) -> Message | None:
    """A name that breaks its pattern, said as the rule names follow (an old ``?name``
    parameter gets its own code and fix)."""
    if kind == "string_pattern_mismatch":
        if ctx.get("pattern") == REF_PATTERN and isinstance(value, str) \
                and value.startswith("?"):
            return "old-param-syntax", old_param_message(value), None
        text = _PATTERN_TEXT.get(ctx.get("pattern", ""), f"does not match {ctx.get('pattern')}")
        return "bad-name", f"{describe(value)} {text}", None
    if kind == "string_too_long":
        return "bad-name", (f"{describe(value)} is longer than "
                            f"{plural(int(ctx.get('max_length', 0)), 'character')}"), None
    return None


def _choice_message(kind: str, ctx: dict[str, Any], value: Any) -> Message | None:
    """A value outside a closed set (a literal, a union's tag, a shape's or change's
    kind): the options, and the closest of them."""
    if kind == "literal_error":
        options = [o.strip().strip("'") for o in
                   str(ctx.get("expected", "")).replace(" or ", ",").split(",")]
        listed = ", ".join(f"'{o}'" for o in options)
        return "bad-value", (f"{describe(value)} is not one of {listed}"
                             f"{did_you_mean(str(value), options, known=0)}"), None
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        key = str(ctx.get("discriminator", "kind")).strip("'")
        options = [o.strip().strip("'") for o in str(ctx.get("expected_tags", "")).split(",")]
        listed = ", ".join(f"'{o}'" for o in options)
        if kind == "union_tag_not_found":
            return "missing-key", f"missing required key '{key}' (one of {listed})", None
        tag = str(ctx.get("tag", ""))
        return "bad-value", (f"unknown {key} '{tag}': expected one of {listed}"
                             f"{did_you_mean(tag, options, known=0)}"), key
    if kind in ("shape_kind", "change_kind"):
        return _kind_message(kind, value)
    if kind == "union_kind":
        return "bad-type", (f"expected {' or '.join(ctx['wanted'])}, got "
                            f"{describe(value)}"), None
    return None


def _value_message(err: dict[str, Any], kind: str, ctx: dict[str, Any],
                   value: Any) -> Message:
    """Lengths, bounds, our own validators' messages, and the rest in pydantic's words
    (the codes stay a closed set: docs/manifest.md)."""
    if kind == "finite_number":
        return "bad-value", f"expected a finite number, got {describe(value)}", None
    if kind in ("too_short", "too_long"):
        return "bad-length", _length_message(kind, ctx), None
    bound = next((b for b in _BOUNDS if b in ctx), None)
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal") and bound:
        why = ""
        if abs(float(ctx[bound])) in (MAX_EXTENT, MAX_MASS):
            why = (" (tasp's bound on every length, coordinate and joint value is 1000 m or "
                   "rad, on masses and costs 1e5: see docs/manifest.md)")
        return "out-of-range", (f"expected a number {_BOUNDS[bound]} {ctx[bound]:g}, got "
                                f"{describe(value)}{why}"), None
    if kind in _OWN_CODES:
        return _OWN_CODES[kind], str(ctx.get("msg", err["msg"])), ctx.get("at")
    if kind == "range_order":
        return "range-order", err["msg"], None
    if kind == "string_too_short":
        return "bad-value", f"expected a non-empty string, got {describe(value)}", None
    if kind == "value_error":
        return "invalid", str(err["msg"]).removeprefix("Value error, "), None
    return "invalid", str(err["msg"]), None


def _length_message(kind: str, ctx: dict[str, Any]) -> str:
    n = int(ctx.get("actual_length") or 0)
    what = str(ctx.get("field_type", "List"))
    if what == "Tuple":
        want = ctx.get("max_length") if kind == "too_long" else ctx.get("min_length")
        return f"expected {want} values, got {n}"
    noun = "entry" if what == "Dictionary" else "item"
    noun_n = plural(n, noun).replace("entrys", "entries")
    if kind == "too_short":
        want = int(ctx.get("min_length") or 0)
        return f"expected at least {plural(want, noun).replace('entrys', 'entries')}, got {noun_n}"
    want = int(ctx.get("max_length") or 0)
    return f"expected at most {plural(want, noun).replace('entrys', 'entries')}, got {noun_n}"


_KIND_KEYS = {"shape_kind": ("shape", ("box", "cylinder", "sphere", "mesh")),
              "change_kind": ("change", ("model", "attach", "detach", "release"))}


def _kind_message(kind: str, value: Any) -> tuple[str, str, str | None]:
    """A shape or change whose kind key is absent: name what was found, and point at it."""
    what, keys = _KIND_KEYS[kind]
    listed = ", ".join(keys[:-1]) + " or " + keys[-1]
    if not isinstance(value, dict):
        return "bad-type", (f"a {what} is a mapping with one of {listed}, got "
                            f"{describe(value)}"), None
    stray = [k for k in value if k not in ("xyz", "rpy", "color", "scale", "group", "onto",
                                           "of", "to", "from")]
    if stray:
        hint = did_you_mean(str(stray[0]), keys, known=0)
        return "bad-value", f"a {what} needs one of {listed}; found '{stray[0]}'{hint}", stray[0]
    return "bad-value", f"a {what} needs one of {listed}", None
