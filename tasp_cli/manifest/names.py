"""The shared lowercase PDDL namespace and the type hierarchy helpers."""

from __future__ import annotations

#: Words that unified-planning's PDDL writer would mangle or that PDDL reserves.
RESERVED = frozenset({
    "and", "or", "not", "imply", "forall", "exists", "when", "either", "object", "define",
    "domain", "problem", "action", "parameters", "precondition", "effect", "types",
    "constants", "predicates", "functions", "requirements", "init", "goal", "objects",
    "at", "over", "all", "start", "end", "increase", "decrease", "assign", "minimize",
    "maximize", "total-cost", "number", "world", "initiation",
})


def type_ancestors(types: dict[str, str | None], name: str) -> list[str]:
    """``name`` and its ancestors up to 'object'; stops on cycles (reported elsewhere)."""
    out = [name]
    seen = {name}
    cur = name
    while True:
        parent = types.get(cur) or "object"
        if cur == "object" or parent in seen:
            break
        out.append(parent)
        seen.add(parent)
        cur = parent
        if cur == "object":
            break
    return out


def is_subtype(types: dict[str, str | None], sub: str, sup: str) -> bool:
    return sup == "object" or sup in type_ancestors(types, sub)
