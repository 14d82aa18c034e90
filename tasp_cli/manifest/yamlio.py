"""Safe YAML loading that keeps the line and column of every node.

Why compose instead of load: composing gives a node graph in which every scalar,
key and collection carries its start mark, so any error found later (by pydantic
or by the cross-reference checks) can point at ``file:line:column``. We build the
plain Python values ourselves, which also lets us refuse what a safe loader should
refuse: tags that would construct objects, alias bombs (expansion is counted),
deep nesting and duplicate keys. What must be refused before parsing (binary
garbage, oversized files, directories) is in ``files.py``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tasp_cli.errors import Diagnostic, InputError, Location
from tasp_cli.manifest import yamlscan
from tasp_cli.manifest.files import display_path, read_text
from tasp_cli.manifest.files import file_error as _fail
from tasp_cli.manifest.yamlscan import TooDeep, TooLarge, bounded_scanner, syntax_message

_STD = "tag:yaml.org,2002:"
#: Plain scalars YAML 1.1 reads as booleans and YAML 1.2 as strings.
_TRUTHY = {"on": True, "yes": True, "off": False, "no": False}
_SCALAR_TAGS = {f"{_STD}{t}" for t in ("null", "bool", "int", "float", "str", "timestamp")}

Path_t = tuple[str | int, ...]


@dataclass
class Document:
    """A parsed YAML file: plain data plus the position of every value and key.

    ``positions[path]`` is where the value at ``path`` starts, ``key_positions[path]``
    where its mapping key starts. Paths are tuples of keys and list indices.
    """

    path: Path
    data: Any
    positions: dict[Path_t, tuple[int, int]] = field(default_factory=dict)
    key_positions: dict[Path_t, tuple[int, int]] = field(default_factory=dict)
    quoted: set[Path_t] = field(default_factory=set)
    flow_lists: set[Path_t] = field(default_factory=set)
    #: findings that do not make the file invalid (severity "warning"), in file order
    warnings: list[Diagnostic] = field(default_factory=list)

    @property
    def display(self) -> str:
        return display_path(self.path)

    def location(self, path: Path_t = (), *, key: bool = False, offset: int = 0) -> Location:
        """Location of the value (or key) at ``path``, or of its nearest ancestor."""
        p = tuple(path)
        while True:
            table = self.key_positions if key else self.positions
            if p in table:
                line, col = table[p]
                if offset and p not in self.quoted:
                    col += offset
                elif offset:
                    col += offset + 1
                return Location(self.display, line, col)
            if key and p in self.positions:
                line, col = self.positions[p]
                return Location(self.display, line, col)
            if not p:
                return Location(self.display, 1, 1)
            p = p[:-1]
            key = False
            offset = 0

    def get(self, path: Path_t, default: Any = None) -> Any:
        node = self.data
        for part in path:
            try:
                node = node[part]
            except (KeyError, IndexError, TypeError):
                return default
        return node


def load(path: str | Path) -> Document:
    """Load one YAML document with positions; raise InputError with locations on failure."""
    p = Path(path)
    text = read_text(p)
    return loads(text, p)


def _short_tag(tag: str) -> str:
    return "!!" + tag[len(_STD):] if tag.startswith(_STD) else tag


def loads(text: str, path: Path) -> Document:
    """Parse YAML text that claims to come from ``path`` (locations and relative paths)."""
    from ruamel.yaml import YAML
    from ruamel.yaml.error import MarkedYAMLError, YAMLError
    from ruamel.yaml.reader import ReaderError

    from tasp_cli.manifest import yamlfast

    yaml = YAML(typ="safe", pure=True)
    yaml.Scanner = bounded_scanner()
    try:
        nodes = _compose_fast(yaml, text)
        if nodes is None:
            nodes = list(_compose_all(yaml, text))
    except TooDeep as exc:
        raise _fail(path, "too-deep", yamlscan.too_deep(),
                    exc.mark.line + 1, exc.mark.column + 1) from None
    except (TooLarge, yamlfast.TooLarge) as exc:
        raise _fail(path, "too-large", f"the document has more than {yamlscan.MAX_VALUES} "
                    "values (tasp documents hold far fewer: refused while parsing, so a huge file "
                    "costs no more than its first values)", exc.mark.line + 1,
                    exc.mark.column + 1) from None
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        raise _fail(path, "yaml-syntax", syntax_message(exc, text, line, col), line,
                    col) from None
    except ReaderError as exc:  # a control character: ruamel gives an offset, not a mark
        pos = max(0, min(int(exc.position), len(text)))
        line = text.count("\n", 0, pos) + 1
        col = pos - (text.rfind("\n", 0, pos) + 1) + 1
        ch = exc.character
        code = ord(ch) if isinstance(ch, str) and ch else int(ch or 0)
        raise _fail(path, "yaml-syntax", f"character U+{code:04X} is not allowed in YAML text "
                    "(a control character: is this a binary file?)", line, col) from None
    except RecursionError:  # a last resort: the scanner bounds depth first
        raise _fail(path, "too-deep", yamlscan.too_deep(), 1, 1) from None
    except YAMLError as exc:
        raise _fail(path, "yaml-syntax", f"invalid YAML: {exc}", 1, 1) from None
    if not nodes or nodes[0] is None:
        raise _fail(path, "empty-file", "file is empty: expected a YAML mapping with 'tasp: 1'",
                    1, 1)
    if len(nodes) > 1:
        mark = nodes[1].start_mark
        raise _fail(path, "multiple-documents", "expected one YAML document, found several",
                    mark.line + 1, mark.column + 1)
    doc = Document(path, None)
    builder = _Builder(yaml, doc)
    builder.check_expansion(nodes[0])
    doc.data = builder.build(nodes[0], (), 0)
    if builder.diagnostics:
        raise InputError(builder.diagnostics)
    return doc


def _compose_fast(yaml: Any, text: str) -> list[Any] | None:
    """The plain subset composed quickly (see yamlfast.py); None leaves it to ruamel."""
    from tasp_cli.manifest import yamlfast

    try:
        root = yamlfast.compose(text, yaml.resolver, yamlscan.MAX_VALUES)
    except yamlfast.Unsupported:
        return None
    return [] if root is None else [root]


def _compose_all(yaml: Any, text: str) -> Iterator[Any]:
    """Compose every document; ruamel's composer is recursive, hence RecursionError above."""
    yield from yaml.compose_all(text)


class _Builder:
    """Turn composed nodes into plain values, recording positions and refusing hazards."""

    def __init__(self, yaml: Any, doc: Document) -> None:
        self.yaml = yaml
        self.doc = doc
        self.count = 0
        self.diagnostics: list[Diagnostic] = []

    def _loc(self, node: Any) -> Location:
        m = node.start_mark
        return Location(self.doc.display, m.line + 1, m.column + 1)

    def _error(self, node: Any, code: str, message: str) -> None:
        self.diagnostics.append(Diagnostic(self._loc(node), code, message))

    def check_expansion(self, root: Any) -> None:
        """Refuse a document whose aliases expand to more than MAX_NODES nodes.

        Why before building: an alias is one shared node in the composed graph, so
        sizes memoised per node cost only the unique nodes; building a billion-laughs
        document would expand every alias first.
        """
        sizes: dict[int, int] = {}
        active: set[int] = set()

        def size(node: Any) -> int:
            key = id(node)
            if key in active:
                raise InputError([Diagnostic(self._loc(node), "recursive-alias",
                                             "an alias refers to a collection that contains "
                                             "it: the value would be infinite")])
            if key not in sizes:
                active.add(key)
                children = node.value if isinstance(node.value, list) else []
                total = 1
                for child in children:
                    for part in child if isinstance(child, tuple) else (child,):
                        total += size(part)
                sizes[key] = total
                active.discard(key)
            return sizes[key]

        if size(root) <= yamlscan.MAX_NODES:
            return
        node = root
        while True:  # descend to the smallest collection that is still too large
            children = node.value if isinstance(node.value, list) else []
            parts = [p for c in children for p in (c if isinstance(c, tuple) else (c,))]
            big = [p for p in parts if size(p) > yamlscan.MAX_NODES]
            if not big:
                break
            node = big[0]
        raise InputError([Diagnostic(self._loc(node), "too-large",
                                     yamlscan.too_many_nodes())])

    def build(self, node: Any, path: Path_t, depth: int) -> Any:
        from ruamel.yaml.nodes import MappingNode, ScalarNode, SequenceNode

        self.count += 1
        if self.count > yamlscan.MAX_NODES:
            raise InputError([Diagnostic(self._loc(node), "too-large",
                                         yamlscan.too_many_nodes())])
        if depth > yamlscan.MAX_DEPTH:
            raise InputError([Diagnostic(self._loc(node), "too-deep",
                                         yamlscan.too_deep())])
        m = node.start_mark
        self.doc.positions[path] = (m.line + 1, m.column + 1)
        tag = str(node.tag) if node.tag is not None else ""
        if isinstance(node, ScalarNode):
            if getattr(node, "style", None) in ("'", '"'):
                self.doc.quoted.add(path)
            self._truthy(node)
            return self._scalar(node, tag)
        if isinstance(node, SequenceNode):
            if tag and tag != f"{_STD}seq":
                self._error(node, "yaml-tag", f"YAML tag '{_short_tag(tag)}' is not allowed "
                            "(tasp files are plain data)")
            if getattr(node, "flow_style", False):
                self.doc.flow_lists.add(path)
            return [self.build(item, (*path, i), depth + 1) for i, item in enumerate(node.value)]
        if isinstance(node, MappingNode):
            if tag and tag != f"{_STD}map":
                self._error(node, "yaml-tag", f"YAML tag '{_short_tag(tag)}' is not allowed "
                            "(tasp files are plain data)")
            return self._mapping(node, path, depth)
        self._error(node, "yaml-syntax", "unsupported YAML node")
        return None

    def _truthy(self, node: Any) -> None:
        """Warn about a plain on/off/yes/no: YAML 1.1 parsers (PyYAML, many linters and
        tools) read it as a boolean, tasp (YAML 1.2) as a string, so the two disagree."""
        value = node.value
        if getattr(node, "style", None) is None and isinstance(value, str) and \
                value.lower() in _TRUTHY:
            self.doc.warnings.append(Diagnostic(
                self._loc(node), "truthy",
                f"plain '{value}' is the string '{value}' here (YAML 1.2) but a boolean "
                f"({str(_TRUTHY[value.lower()]).lower()}) to YAML 1.1 parsers such as "
                f"PyYAML: quote it ('{value}')", severity="warning"))

    def _scalar(self, node: Any, tag: str) -> Any:
        if tag not in _SCALAR_TAGS:
            self._error(node, "yaml-tag", f"YAML tag '{_short_tag(tag)}' is not allowed (tasp "
                        "files are plain data: no tags that construct objects)")
            return node.value
        if tag == f"{_STD}timestamp":
            return node.value
        try:
            return self.yaml.constructor.construct_object(node, deep=True)
        except Exception:  # a malformed scalar of a standard tag, such as !!int abc
            self._error(node, "yaml-syntax", f"cannot read {node.value!r} as {tag.rsplit(':')[-1]}")
            return node.value

    def _mapping(self, node: Any, path: Path_t, depth: int) -> dict[str, Any]:
        from ruamel.yaml.nodes import MappingNode, ScalarNode

        out: dict[str, Any] = {}
        first_seen: dict[str, Any] = {}
        for key_node, value_node in node.value:
            if str(key_node.tag) == f"{_STD}merge":
                sources = ([value_node] if isinstance(value_node, MappingNode)
                           else value_node.value)
                for src in sources if isinstance(sources, list) else []:
                    if isinstance(src, MappingNode):
                        merged = self._mapping(src, path, depth + 1)
                        for k, v in merged.items():
                            out.setdefault(k, v)
                continue
            if not isinstance(key_node, ScalarNode):
                self._error(key_node, "yaml-syntax", "mapping keys must be plain names")
                continue
            self._truthy(key_node)
            key = self._scalar(key_node, str(key_node.tag))
            key = "null" if key is None else str(key).lower() if isinstance(key, bool) else str(key)
            if key in first_seen:
                prev = first_seen[key].start_mark
                self._error(key_node, "duplicate-key",
                            f"duplicate key '{key}' (first defined at line {prev.line + 1})")
                continue
            first_seen[key] = key_node
            child = (*path, key)
            km = key_node.start_mark
            self.doc.key_positions[child] = (km.line + 1, km.column + 1)
            out[key] = self.build(value_node, child, depth + 1)
        return out
