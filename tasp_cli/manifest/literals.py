"""The literal grammar of preconditions, effects, initial facts and goals.

A literal is ``[not] predicate(arg, ...)``; ``predicate`` and ``predicate()`` both
mean a nullary predicate. Arguments are ``$param`` (skill parameters) or object
names; PDDL's ``?param`` is refused with the fix (see common.PARAM_SIGIL).
The grammar is parsed once, here, and a syntax error carries the offset of
the offending character so the message can point inside the YAML string.
"""

from __future__ import annotations

import re
from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict, PlainSerializer, WithJsonSchema
from pydantic_core import PydanticCustomError

from tasp_cli.manifest.common import old_param_message

NAME = r"[A-Za-z][A-Za-z0-9_-]*"
_TOKEN = re.compile(rf"\s*(?:(?P<var>\${NAME})|(?P<old>\?{NAME})|(?P<name>{NAME})"
                    rf"|(?P<punct>[(),])|(?P<bad>\S))")
LITERAL_PATTERN = rf"^\s*(not\s+)?{NAME}\s*(\(\s*(\$?{NAME}\s*(,\s*\$?{NAME}\s*)*)?\))?\s*$"


class Lit(BaseModel):
    """A parsed literal; ``str(lit)`` gives back the canonical source form."""

    model_config = ConfigDict(frozen=True)

    negated: bool = False
    predicate: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        body = f"{self.predicate}({', '.join(self.args)})"
        return f"not {body}" if self.negated else body

    @property
    def positive(self) -> Lit:
        return Lit(predicate=self.predicate, args=self.args)


def _syntax(message: str, offset: int) -> PydanticCustomError:
    return PydanticCustomError("literal_syntax", "{msg}", {"msg": message, "offset": offset})


def parse_literal(text: str) -> Lit:
    """Parse one literal; raise a PydanticCustomError whose ctx has the column offset."""
    tokens: list[tuple[str, str, int]] = []
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:  # only trailing whitespace is left
            break
        kind = m.lastgroup or "bad"
        start = m.start(kind)
        tokens.append((kind, m.group(kind), start))
        pos = m.end()
    if not tokens:
        raise _syntax("empty literal: expected 'predicate(args)'", 0)
    for kind, value, start in tokens:
        if kind == "bad":
            raise _syntax(f"unexpected character {value!r} in literal", start)
        if kind == "old":
            raise _syntax(old_param_message(value), start)
    i = 0
    negated = False
    if tokens[0][:2] == ("name", "not") and len(tokens) > 1 and tokens[1][0] == "name":
        negated = True
        i = 1
    kind, name, start = tokens[i]
    if kind != "name":
        raise _syntax(f"expected a predicate name, found {name!r}", start)
    i += 1
    args: list[str] = []
    if i < len(tokens):
        kind, value, start = tokens[i]
        if value != "(":
            raise _syntax(f"expected '(' after '{name}', found {value!r}", start)
        i += 1
        expect_arg = True
        closed = False
        while i < len(tokens):
            kind, value, start = tokens[i]
            i += 1
            if expect_arg and kind in ("var", "name"):
                args.append(value)
                expect_arg = False
            elif expect_arg and value == ")" and not args:
                closed = True
                break
            elif not expect_arg and value == ",":
                expect_arg = True
            elif not expect_arg and value == ")":
                closed = True
                break
            else:
                what = "an argument" if expect_arg else "',' or ')'"
                raise _syntax(f"expected {what}, found {value!r}", start)
        if not closed:
            raise _syntax("missing ')' at the end of the literal", len(text.rstrip()))
        if i < len(tokens):
            raise _syntax(f"unexpected {tokens[i][1]!r} after the literal", tokens[i][2])
    return Lit(negated=negated, predicate=name, args=tuple(args))


def _coerce(value: Any) -> Any:
    if isinstance(value, Lit):
        return value
    if not isinstance(value, str):
        kind = ("a mapping" if isinstance(value, dict) else "a list" if isinstance(value, list)
                else "nothing (null)" if value is None else repr(value))
        raise PydanticCustomError("literal_type", "{msg}",
                                  {"msg": f"a literal must be a string such as 'holding($o)', "
                                          f"not {kind}"})
    return parse_literal(value)


LiteralExpr = Annotated[
    Lit,
    BeforeValidator(_coerce),
    PlainSerializer(str, return_type=str),
    WithJsonSchema({"type": "string", "pattern": LITERAL_PATTERN,
                    "description": "A literal: [not] predicate(arg, ...); args are $params "
                                   "or object names"}),
]
