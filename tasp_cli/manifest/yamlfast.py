"""A fast composer for the plain subset of YAML that tasp files are written in.

Why: ruamel's pure-Python scanner reads a character at a time and costs ~0.1 s per
command on the shipped files, a sixth of `tasp validate`'s budget. Manifests and
problems use a small, regular part of YAML: block mappings with plain keys, block
sequences, single-line scalars, and flow collections (possibly over several lines).
This module composes exactly that part, line by line with regular expressions, into
the same ruamel node objects (tags resolved by ruamel's own resolver, the same start
marks, styles and flow styles), so everything downstream is unchanged.

It never decides anything it is unsure of: anchors, aliases, tags, block scalars,
multi-line plain scalars, empty values, explicit keys, document markers, tabs,
escapes, control characters, deep nesting, and anything malformed raise `Unsupported`,
and the caller composes the text with ruamel instead, whose behaviour (and error
messages) is the reference. `tests/manifest/test_yamlfast.py` checks node-for-node
equality with ruamel on every YAML file in the repository and on generated documents.
"""

from __future__ import annotations

import re
from typing import Any

from tasp_cli.manifest.yamlscan import MAX_DEPTH

#: Nesting beyond this is left to ruamel, which reports it (with its own limit).
_MAX_NEST = MAX_DEPTH // 2

# ASCII text with newlines only: tabs, CR, control characters and any non-ASCII text
# (BOM, NEL, line separators, which change how lines are counted) are left to ruamel.
# (A class of the Unicode ranges YAML allows costs 16 ms to compile, a fast path's
# whole saving on a small file.)
_REFUSED_CHARS = re.compile("[^\n\x20-\x7e]")
# Lines that start documents or directives, and characters that start YAML constructs
# this subset does not compose (anchors, aliases, tags, block scalars, directives, ...).
_DOC_MARKER = re.compile(r"^(?:---|\.\.\.)(?:[ \n]|$)|^%", re.M)
_PLAIN_START_BAD = set("#,[]{}&*!|>'\"%@`")
_KEY = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.\-/]*")
# A block plain scalar runs to the end of the line, a comment (" #"), or ": ".
_BLOCK_PLAIN = re.compile(r"[^\n]*?(?=[ ]+#|[ ]*$|:[ ]|:$)", re.M)
# A flow plain scalar also stops at a flow indicator, and at a ':' that ends a key;
# a ':' followed by anything but a name character is left to ruamel.
_FLOW_PLAIN = re.compile(r"(?:[^\n,\[\]{}:]|:(?=[A-Za-z0-9_./?$]))*?"
                         r"(?=[ ]+#|[ ]*[\n,\[\]{}]|[ ]*:(?![A-Za-z0-9_./?$])|[ ]*$)", re.M)
# A continuation line of a multi-line plain scalar: text only, no comment, no ': '.
_CONTINUATION = re.compile(r"[ ]*([^\s#\-?:,\[\]{}&*!|>'\"%@`][^\n]*?)[ ]*$", re.M)
_SINGLE = re.compile(r"'((?:[^'\n]|'')*)'")
_DOUBLE = re.compile(r'"([^"\\\n]*)"')
_SPACES = re.compile(r"[ ]*")
_SKIP_FLOW = re.compile(r"(?:[ \n]+|(?<=[ \n])#[^\n]*)*")


class Unsupported(Exception):
    """The text uses YAML this composer leaves to ruamel (or is not valid YAML)."""


class _Mark:
    """A start mark as ruamel's nodes carry it (0-based line and column)."""

    __slots__ = ("column", "index", "line", "name")

    def __init__(self, line: int, column: int, index: int) -> None:
        self.line = line
        self.column = column
        self.index = index
        self.name = "<unicode string>"


class TooLarge(Exception):
    """More values than the document may have (``mark``: where the cap was reached)."""

    def __init__(self, mark: _Mark) -> None:
        super().__init__("too many values")
        self.mark = mark


class _Composer:
    def __init__(self, text: str, resolver: Any, limit: int) -> None:
        from ruamel.yaml.nodes import MappingNode, ScalarNode, SequenceNode

        self.text = text
        self.n = len(text)
        self.resolver = resolver
        self.Scalar, self.Seq, self.Map = ScalarNode, SequenceNode, MappingNode
        self.map_tag = resolver.resolve(MappingNode, None, (True, False))
        self.seq_tag = resolver.resolve(SequenceNode, None, (True, False))
        self.str_tag = resolver.resolve(ScalarNode, "", (False, True))
        # line numbers counted from the last mark asked for (composition moves forward),
        # not from a table of every line start: that table costs seconds and hundreds of
        # MB on a huge file before the value count below can refuse it
        self._last = (0, 0)
        self.count = 0
        self.limit = limit

    # -- positions ----------------------------------------------------------------
    def mark(self, pos: int) -> _Mark:
        last, line = self._last
        if pos >= last:
            line += self.text.count("\n", last, pos)
        else:
            line -= self.text.count("\n", pos, last)
        self._last = (pos, line)
        return _Mark(line, self.col(pos), pos)

    def col(self, pos: int) -> int:
        return pos - (self.text.rfind("\n", 0, pos) + 1)

    def dash(self, pos: int) -> bool:
        """A block sequence entry starts at `pos`: '-' followed by a blank."""
        return self.text[pos] == "-" and (pos + 1 >= self.n or self.text[pos + 1] in " \n")

    def sibling(self, end: int, col: int, entry_is_dash: bool, why: str) -> tuple[int, bool]:
        """After a collection's entry ending at `end`: (where the next entry starts, True)
        if one follows at `col`, else (where this collection ends, False)."""
        nxt = self.next_content(end)
        if nxt >= self.n:
            return nxt, False
        c = self.col(nxt)
        if c > col:
            raise Unsupported(why)
        if c < col or self.dash(nxt) != entry_is_dash:
            return end, False
        return nxt, True

    def next_content(self, pos: int) -> int:
        """The position of the next character that is not blank, comment or newline."""
        text, n = self.text, self.n
        while pos < n:
            c = text[pos]
            if c == " " or c == "\n":
                pos += 1
            elif c == "#":
                if pos > 0 and text[pos - 1] not in " \n":
                    raise Unsupported("comment without a space before it")
                nl = text.find("\n", pos)
                pos = n if nl < 0 else nl
            else:
                break
        return pos

    def end_of_line(self, pos: int) -> int:
        """After a value: only spaces and a comment may follow on its line."""
        text = self.text
        pos = _SPACES.match(text, pos).end()  # type: ignore[union-attr]
        if pos >= self.n or text[pos] == "\n":
            return pos
        if text[pos] == "#" and text[pos - 1] == " ":
            nl = text.find("\n", pos)
            return self.n if nl < 0 else nl
        raise Unsupported("text after a value")

    # -- documents ----------------------------------------------------------------
    def document(self) -> Any:
        pos = self.next_content(0)
        if pos >= self.n:
            return None
        node, pos = self.block(pos, -1, 0)
        if self.next_content(pos) < self.n:
            raise Unsupported("text after the document")
        return node

    def block(self, pos: int, parent: int, depth: int) -> tuple[Any, int]:
        """A block node starting at `pos` (its first character), deeper than `parent`."""
        if depth > _MAX_NEST:
            raise Unsupported("deep nesting")
        if self.dash(pos):
            return self.block_seq(pos, depth)
        if self.key_at(pos) is not None:
            return self.block_map(pos, depth)
        return self.inline_value(pos, parent, depth)

    def key_at(self, pos: int) -> tuple[str, int, str | None] | None:
        """(key, position of its ':', quote style) when a plain or simply quoted mapping
        key followed by ': ' starts at `pos` (a quoted key: ``'on':``, which YAML 1.1
        parsers would otherwise read as a boolean)."""
        text, n = self.text, self.n
        style: str | None = None
        if pos < n and text[pos] in "'\"":
            style = text[pos]
            key = (_SINGLE if style == "'" else _DOUBLE).match(text, pos)
            value = key.group(1).replace("''", "'") if key and style == "'" else \
                key.group(1) if key else ""
        else:
            key = _KEY.match(text, pos)
            value = key.group() if key else ""
        if not key:
            return None
        colon = _SPACES.match(text, key.end()).end()  # type: ignore[union-attr]
        if colon < n and text[colon] == ":" and (colon + 1 >= n or text[colon + 1] in " \n"):
            return value, colon, style
        return None

    def block_seq(self, pos: int, depth: int) -> tuple[Any, int]:
        col = self.col(pos)
        items: list[Any] = []
        start = self.mark(pos)
        text, n = self.text, self.n
        while True:
            item_pos = _SPACES.match(text, pos + 1).end()  # type: ignore[union-attr]
            if item_pos >= n or text[item_pos] in "\n#":
                nxt = self.next_content(item_pos)
                if nxt >= n or self.col(nxt) <= col:
                    raise Unsupported("empty sequence item")
                item, end = self.block(nxt, col, depth + 1)
            else:
                if self.dash(item_pos):
                    raise Unsupported("nested compact sequence")
                item, end = self.block(item_pos, col, depth + 1)
            items.append(item)
            pos, more = self.sibling(end, col, True, "sequence item continues")
            if not more:
                break
        return self.Seq(self.seq_tag, items, start, None, flow_style=False), pos

    def block_map(self, pos: int, depth: int) -> tuple[Any, int]:
        col = self.col(pos)
        pairs: list[tuple[Any, Any]] = []
        start = self.mark(pos)
        text, n = self.text, self.n
        while True:
            found = self.key_at(pos)
            if found is None:
                raise Unsupported("mapping key without ': '")
            key, colon, style = found
            key_node = self.scalar(key, pos, style)
            vpos = _SPACES.match(text, colon + 1).end()  # type: ignore[union-attr]
            if vpos >= n or text[vpos] in "\n#":
                nxt = self.next_content(vpos)
                if nxt >= n:
                    raise Unsupported("empty value")
                c = self.col(nxt)
                if c > col or (c == col and self.dash(nxt)):
                    value, end = self.block(nxt, col, depth + 1)
                else:
                    raise Unsupported("empty value")
            else:
                if self.dash(vpos):
                    raise Unsupported("sequence after a key on its line")
                value, end = self.inline_value(vpos, col, depth + 1)
            pairs.append((key_node, value))
            pos, more = self.sibling(end, col, False, "value continues on the next line")
            if not more:
                break
        return self.Map(self.map_tag, pairs, start, None, flow_style=False), pos

    def inline_value(self, pos: int, col: int, depth: int) -> tuple[Any, int]:
        """A value on one line (after `key: `, after `- `, or a whole document): a scalar
        or a flow collection, deeper than `col`."""
        c = self.text[pos]
        if c in "[{'\"":
            node, end = self.flow_or_quoted(pos, col, depth)
            return node, self.end_of_line(end)
        node, end = self.plain(pos, False, col)
        return node, self.end_of_line(end)

    # -- scalars --------------------------------------------------------------------
    def scalar(self, value: str, pos: int, style: str | None) -> Any:
        self.count += 1
        if self.count > self.limit:
            raise TooLarge(self.mark(pos))
        implicit = (style is None, style is not None)
        tag = self.resolver.resolve(self.Scalar, value, implicit) if style is None \
            else self.str_tag
        return self.Scalar(tag, value, self.mark(pos), None, style=style)

    def plain(self, pos: int, flow: bool, parent: int | None = None) -> tuple[Any, int]:
        """A plain scalar; in block context a ':' after it would make it a key."""
        text, n = self.text, self.n
        c = text[pos]
        if c in _PLAIN_START_BAD or c == ":":
            raise Unsupported("indicator at the start of a scalar")
        if c == "?":
            raise Unsupported("'?' (an explicit key, or PDDL's ?name: ruamel reports it)")
        if c == "-" and (text[pos + 1] if pos + 1 < n else "\n") in " \n":
            raise Unsupported("indicator")
        m = (_FLOW_PLAIN if flow else _BLOCK_PLAIN).match(text, pos)
        if not m or m.end() == pos:
            raise Unsupported("scalar")
        end = m.end()
        if not flow and end < n and text[end] == ":":
            raise Unsupported("':' inside a scalar")
        value = m.group().rstrip(" ")
        if not flow and parent is not None:
            value, end = self.continued(value, end, parent)
        return self.scalar(value, pos, None), end

    def continued(self, value: str, end: int, parent: int) -> tuple[str, int]:
        """Fold the continuation lines of a block plain scalar (indented deeper than
        its parent, no blank line, comment or ': ' among them) into one line."""
        text, n = self.text, self.n
        parts = [value]
        while end < n and text[end] == "\n":
            line = end + 1
            m = _CONTINUATION.match(text, line)
            if not m or len(m.group()) - len(m.group().lstrip(" ")) <= parent:
                break
            body = m.group(1)
            if " #" in body or ": " in body or body.endswith(":"):
                raise Unsupported("continuation line with ': ' or a comment")
            parts.append(body)
            end = m.end()
        return " ".join(parts), end

    def quoted(self, pos: int) -> tuple[Any, int]:
        text = self.text
        if text[pos] == "'":
            m = _SINGLE.match(text, pos)
            if not m:
                raise Unsupported("single-quoted scalar")
            return self.scalar(m.group(1).replace("''", "'"), pos, "'"), m.end()
        m = _DOUBLE.match(text, pos)
        if not m:
            raise Unsupported("double-quoted scalar")
        return self.scalar(m.group(1), pos, '"'), m.end()

    # -- flow collections -------------------------------------------------------------
    def flow_or_quoted(self, pos: int, col: int, depth: int) -> tuple[Any, int]:
        c = self.text[pos]
        if c == "[" or c == "{":
            return self.flow(pos, col, depth)
        return self.quoted(pos)

    def skip_flow(self, pos: int, col: int) -> int:
        end = _SKIP_FLOW.match(self.text, pos).end()  # type: ignore[union-attr]
        if end < self.n and self.text[end] == "#":
            raise Unsupported("comment without a space before it")
        if end > pos and "\n" in self.text[pos:end] and end < self.n and self.col(end) <= col:
            raise Unsupported("flow continuation not indented")
        return end

    def flow(self, pos: int, col: int, depth: int) -> tuple[Any, int]:
        if depth > _MAX_NEST:
            raise Unsupported("deep nesting")
        text, n = self.text, self.n
        is_seq = text[pos] == "["
        close = "]" if is_seq else "}"
        start = self.mark(pos)
        items: list[Any] = []
        pos = self.skip_flow(pos + 1, col)
        while True:
            if pos >= n:
                raise Unsupported("unclosed flow collection")
            if text[pos] == close:
                pos += 1
                break
            if is_seq:
                item, pos = self.flow_item(pos, col, depth)
                items.append(item)
            else:
                key, pos = self.flow_item(pos, col, depth, key=True)
                pos = self.skip_flow(pos, col)
                if pos >= n or text[pos] != ":":
                    raise Unsupported("flow mapping entry without ':'")
                after = pos + 1
                if after < n and text[after] not in " \n":
                    raise Unsupported("':' not followed by a space")
                pos = self.skip_flow(after, col)
                if pos >= n or text[pos] in ",}":
                    raise Unsupported("empty flow value")
                value, pos = self.flow_item(pos, col, depth)
                items.append((key, value))
            pos = self.skip_flow(pos, col)
            if pos < n and text[pos] == ",":
                pos = self.skip_flow(pos + 1, col)
                if pos < n and text[pos] in "]}":
                    raise Unsupported("trailing comma")
            elif pos < n and text[pos] != close:
                raise Unsupported("missing ',' in a flow collection")
        if is_seq:
            return self.Seq(self.seq_tag, items, start, None, flow_style=True), pos
        return self.Map(self.map_tag, items, start, None, flow_style=True), pos

    def flow_item(self, pos: int, col: int, depth: int, key: bool = False) -> tuple[Any, int]:
        c = self.text[pos]
        if c == "[" or c == "{":
            if key:
                raise Unsupported("collection as a key")
            return self.flow(pos, col, depth + 1)
        if c == "'" or c == '"':
            node, end = self.quoted(pos)
        else:
            node, end = self.plain(pos, True)
        if not key:
            nxt = self.skip_flow(end, col)
            if nxt < self.n and self.text[nxt] == ":":
                raise Unsupported("single-pair mapping in a flow sequence")
        return node, end


def compose(text: str, resolver: Any, limit: int = 1 << 62) -> Any:
    """The root node of `text` (None for an empty document); `Unsupported` when the
    text needs more of YAML than this subset, so ruamel must compose it; `TooLarge`
    at the scalar past `limit`."""
    if not text.isascii() or _REFUSED_CHARS.search(text) or _DOC_MARKER.search(text):
        raise Unsupported("characters or markers left to ruamel")
    return _Composer(text, resolver, limit).document()
