"""Property: a mutated manifest or problem is either valid or reported with located errors.

Mutations start from the shipped files (and the test fixtures): delete keys, swap a
value's type, rename references, copy a subtree elsewhere, then dump back to YAML;
or damage the text itself (truncate, insert junk, drop or re-indent a line). Whatever
comes out, loading must return a model or raise InputError whose every diagnostic has
a file, a line >= 1 and a column >= 1; any other exception is a bug. Deterministic
(derandomize) and bounded (max_examples), so CI runs the same cases every time.
"""

from __future__ import annotations

import copy
import io
import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tasp_cli.errors import InputError
from tasp_cli.manifest.load import document_kind, load_manifest, load_problem
from tasp_cli.manifest.yamlio import loads

REPO = Path(__file__).resolve().parents[2]
SOURCES = sorted([*(REPO / "manifests").glob("*.yaml"), *(REPO / "problems").glob("*.yaml"),
                  *(Path(__file__).resolve().parent / "fixtures").glob("*.yaml")])
TEXTS = {p: p.read_text() for p in SOURCES}
DATA = {p: loads(TEXTS[p], p).data for p in SOURCES}

SWAPS: list[Any] = [0, -1, 1.5, 1e9, "", "junk", "?nope", "Not-Safe", None, True, [], {},
                    [1, 2], ["a", "b", "c"], {"a": 1}, {"box": [1, 2, 3]}, "a(b", "not x()",
                    "a" * 300, "x/" * 600, "nul\x00byte", float("nan"), -0.0, 10**30]
JUNK = ["", ":", ": ", "[", "]", "{", "}", ",", "- ", "\t", "\n", "  ", "&a ", "*a", "!tag ",
        "!!python/object:os.system ", "? ", "#", "'", '"', "|", ">", "%", "@", "`", "\x00",
        "\x85", "\u2028", "\ufeff", "é", "<<: *a", "---\n", "...\n", "tasp: 2\n", "0x1F"]


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, (*prefix, i))
    return out


def _get(node: Any, path: tuple[Any, ...]) -> Any:
    for part in path:
        node = node[part]
    return node


def _set(root: Any, path: tuple[Any, ...], value: Any) -> Any:
    if not path:
        return value
    _get(root, path[:-1])[path[-1]] = value
    return root


def _strings(node: Any) -> list[str]:
    return [v for p in _paths(node) if isinstance(v := _get(node, p), str)]


@st.composite
def mutated_data(draw: st.DrawFn, source: Path) -> str:
    data = copy.deepcopy(DATA[source])
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(data)
        path = draw(st.sampled_from(paths))
        op = draw(st.sampled_from(["delete", "swap", "rename", "rekey", "copy"]))
        if op == "delete" and path:
            del _get(data, path[:-1])[path[-1]]
        elif op == "rekey" and path and isinstance(_get(data, path[:-1]), dict):
            parent = _get(data, path[:-1])
            new_key = draw(st.sampled_from([f"{path[-1]}x", str(path[-1]).upper(),
                                            *(_strings(data) or ["x"])[:20]]))
            parent[new_key] = parent.pop(path[-1])
        elif op == "swap":
            data = _set(data, path, copy.deepcopy(draw(st.sampled_from(SWAPS))))
        elif op == "rename":
            strings = _strings(data) or ["x"]
            old = _get(data, path)
            base = old if isinstance(old, str) else draw(st.sampled_from(strings))
            new = draw(st.sampled_from([base + "x", base[:-1], base.upper(), "?" + base,
                                        draw(st.sampled_from(strings))]))
            data = _set(data, path, new)
        elif op == "copy":
            data = _set(data, path, copy.deepcopy(_get(data, draw(st.sampled_from(paths)))))
    style = draw(st.sampled_from(["json", "block", "mixed"]))
    if style == "json":  # JSON is YAML 1.2 in flow style, and far quicker to write
        return json.dumps(data, indent=1)
    from ruamel.yaml import YAML

    yaml = YAML(typ="safe", pure=True)
    yaml.default_flow_style = False if style == "block" else None
    buf = io.StringIO()
    yaml.dump(data, buf)
    return buf.getvalue()


@st.composite
def mutated_text(draw: st.DrawFn, source: Path) -> str:
    text = TEXTS[source]
    op = draw(st.sampled_from(["truncate", "insert", "drop-line", "indent-line"]))
    pos = draw(st.integers(0, len(text)))
    if op == "truncate":
        return text[:pos]
    if op == "insert":
        return text[:pos] + draw(st.sampled_from(JUNK)) + text[pos:]
    lines = text.splitlines(keepends=True)
    i = draw(st.integers(0, len(lines) - 1))
    lines[i] = "" if op == "drop-line" else " " * draw(st.integers(1, 3)) + lines[i]
    return "".join(lines)


@st.composite
def cases(draw: st.DrawFn) -> tuple[Path, str]:
    source = draw(st.sampled_from(SOURCES))
    text = draw(mutated_data(source) if draw(st.booleans()) else mutated_text(source))
    return source, text


def _validate(source: Path, text: str) -> None:
    """Load as the CLI does; the fake name sits beside the original, so relative paths work."""
    doc = loads(text, source.with_name(f"fuzz_{source.name}"))
    if document_kind(doc) == "problem":
        load_problem(doc)
    else:
        load_manifest(doc)


@pytest.mark.slow
@settings(max_examples=200, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(cases())
def test_mutations_are_accepted_or_located(case: tuple[Path, str]) -> None:
    source, text = case
    try:
        _validate(source, text)
    except InputError as exc:
        assert exc.diagnostics, "an InputError must carry its diagnostics"
        for d in exc.diagnostics:
            assert d.location is not None, d
            assert d.location.file, d
            assert d.location.line >= 1 and d.location.column >= 1, d.format()
            assert d.code and d.message, d
