"""ruamel's YAML scanner with tasp's bounds, and short texts for its syntax errors.

Why apart from ``yamlio``: the bounds (depth, values) must act inside the scanner,
before anything recursive or quadratic runs, so they live with the scanner subclass;
``yamlio`` composes and builds values, ``yamlfast`` reads the plain subset with the
same limits.
"""

from __future__ import annotations

import re
from typing import Any

from tasp_cli.manifest.common import old_param_message

#: Nesting deeper than this is refused (real manifests nest fewer than 10 levels).
MAX_DEPTH = 64
#: Nodes after alias expansion; a billion-laughs document exceeds it quickly.
MAX_NODES = 200_000
#: Values written in a document, counted while parsing, so a huge list is refused after
#: its first MAX_VALUES values whatever the size cap (the largest shipped or generated
#: document has about 1,000; a problem of 1,000 objects about 20,000).
MAX_VALUES = 50_000


def too_deep() -> str:
    return f"nesting is deeper than {MAX_DEPTH} levels"


def too_many_nodes() -> str:
    return f"document expands to more than {MAX_NODES} values through aliases (an alias bomb?)"


class TooDeep(Exception):
    """Raised by the scanner as soon as nesting passes MAX_DEPTH (carries the mark)."""

    def __init__(self, mark: Any) -> None:
        super().__init__("too deep")
        self.mark = mark


class TooLarge(Exception):
    """Raised by the scanner at the value past MAX_NODES (carries the mark)."""

    def __init__(self, mark: Any) -> None:
        super().__init__("too many values")
        self.mark = mark


def bounded_scanner() -> Any:
    """ruamel's scanner, refusing deep nesting while it scans.

    Why here: the depth must be bounded before anything recursive runs (ruamel's
    composer recurses per level), and before the scanner's simple-key bookkeeping,
    which is quadratic in the flow depth (10k ``[`` take seconds otherwise). The
    scanner is otherwise ruamel's own: tasp files are plain YAML 1.2, read the same
    way by every stock parser.
    """
    from ruamel.yaml.scanner import Scanner

    class BoundedScanner(Scanner):  # type: ignore[misc]
        def fetch_flow_collection_start(self, token_class: Any, to_push: str) -> None:
            if self.flow_level + len(self.indents) >= MAX_DEPTH:
                raise TooDeep(self.reader.get_mark())
            super().fetch_flow_collection_start(token_class, to_push)

        def add_indent(self, column: int) -> bool:
            if len(self.indents) >= MAX_DEPTH:
                raise TooDeep(self.reader.get_mark())
            return bool(super().add_indent(column))

        def _one_more(self) -> None:
            self.tasp_values = getattr(self, "tasp_values", 0) + 1
            if self.tasp_values > MAX_VALUES:
                raise TooLarge(self.reader.get_mark())

        def fetch_plain(self) -> None:
            self._one_more()
            super().fetch_plain()

        def fetch_flow_scalar(self, style: Any) -> None:
            self._one_more()
            super().fetch_flow_scalar(style)

        def fetch_block_scalar(self, style: Any) -> None:
            self._one_more()
            super().fetch_block_scalar(style)

    return BoundedScanner


_OLD_PARAM = re.compile(r"\?([A-Za-z_][A-Za-z0-9_-]*)")


def _old_param_at(text: str, line: int, col: int) -> str | None:
    """PDDL's ``?name`` at or just before a syntax error's mark (1-based), if any.

    Why look: ``{to: ?to}`` is the one syntax error an author of PDDL makes by habit;
    stock parsers report it as "expected the node content, but found '?'".
    """
    lines = text.split("\n")
    if not 1 <= line <= len(lines):
        return None
    for m in _OLD_PARAM.finditer(lines[line - 1]):
        if m.start() <= col - 1 <= m.end():
            return m.group()
    return None


def syntax_message(exc: Any, text: str = "", line: int = 0, col: int = 0) -> str:
    """A short, friendly text for a ruamel syntax error."""
    old = _old_param_at(text, line, col)
    if old is not None:
        return old_param_message(old)
    problem = str(exc.problem or "")
    if "character '\\t'" in problem:
        return "a tab character cannot indent YAML: use spaces"
    msg = " ".join(x for x in (exc.context, exc.problem) if x) or "invalid YAML"
    return f"invalid YAML: {msg}"
