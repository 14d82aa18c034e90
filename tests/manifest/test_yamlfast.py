"""The fast composer gives ruamel's nodes, node for node, or leaves the text to ruamel.

The reference is ruamel composing with tasp's scanner (what `yamlio` falls back to):
for every YAML file in the repository and for generated documents, either the fast
composer raises `Unsupported` or both trees agree on node kind, tag, value, style,
flow style and start mark. The shipped files must take the fast path (that is the
point of it), and what the fast path refuses must still load as before.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ruamel.yaml import YAML

from tasp_cli.errors import InputError
from tasp_cli.manifest import yamlfast, yamlio, yamlscan

ROOT = Path(__file__).resolve().parents[2]
FILES = sorted(p for p in ROOT.glob("**/*.yaml")
               if not {".venv", "out", ".git"} & set(p.relative_to(ROOT).parts))
SHIPPED = sorted([*ROOT.glob("manifests/**/*.yaml"), *ROOT.glob("problems/**/*.yaml")])


def _yaml() -> Any:
    y = YAML(typ="safe", pure=True)
    y.Scanner = yamlscan.bounded_scanner()
    return y


def _reference(text: str) -> list[Any] | None:
    try:
        return list(_yaml().compose_all(text))
    except Exception:  # any ruamel error: the fast path must not accept this text
        return None


def _same(a: Any, b: Any, where: str = "") -> None:
    assert type(a) is type(b), where
    assert str(a.tag) == str(b.tag), where
    assert (a.start_mark.line, a.start_mark.column) == (b.start_mark.line, b.start_mark.column), \
        f"{where}: {a!r}"
    if isinstance(a.value, str):
        assert a.value == b.value, where
        assert (a.style or None) == (b.style or None), where
        return
    assert bool(getattr(a, "flow_style", False)) == bool(getattr(b, "flow_style", False)), where
    assert len(a.value) == len(b.value), where
    for i, (x, y) in enumerate(zip(a.value, b.value, strict=True)):
        if isinstance(x, tuple):
            _same(x[0], y[0], f"{where}/{i}k")
            _same(x[1], y[1], f"{where}/{i}v")
        else:
            _same(x, y, f"{where}/{i}")


def check_text(text: str) -> bool:
    """Assert agreement; True when the fast path accepted the text."""
    try:
        fast = yamlfast.compose(text, _yaml().resolver)
    except yamlfast.Unsupported:
        return False
    ref = _reference(text)
    assert ref is not None, "the fast path accepted text that ruamel refuses"
    if fast is None:
        assert ref == []
    else:
        assert len(ref) == 1
        _same(fast, ref[0])
    return True


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_repository_files_agree_with_ruamel(path: Path) -> None:
    check_text(path.read_text(encoding="utf-8", errors="replace"))


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT)))
def test_shipped_files_take_the_fast_path(path: Path) -> None:
    assert check_text(path.read_text(encoding="utf-8"))


CASES = [
    "a: 1\nb: [1, 2.5, -3e2, true, null, ~, x]\n",
    "a:\n  - {x: 1, y: $obj}\n  - [a, 'b''c', \"d\"]\n",
    "a:\n- 1\n- 2\nb: 3\n",
    "seq:\n  - name: x\n    v: [1,\n        2]\n  - name: y\n",
    "d: this is\n  folded over\n  three lines\ne: 1\n",
    "k: v # comment\n# full line\nm: {a: b:c, d: mod.sub:call}\n",
    "x: 0x1F\ny: 0o17\nz: .inf\nw: 1_000\nv: 2026-12-13\n",
    "- a\n- b: c\n  d: e\n",
    "a: b:c\n", "a: 'q' # c\n", "a: \"x: y\"\n", "'k': v\n", "a: [x:b, c]\n",
    "a: {x: b :c}\n", "top\n", "", "# only a comment\n", "a: -1\nb: -x\n",
    "a: x#y\n", "a: [a#b]\n", "a:   \n  b\n", "a: {\n  b: 1}\n",
]
REFUSED = [
    "a: &x 1\nb: *x\n", "a: !!str 1\n", "a: |\n  text\n", "a:\n", "--- a\n", "a: [1, 2,]\n",
    "a:\tb\n", "a: b\r\n", "a: \"esc\\n\"\n", "? a\n: b\n", "a: [b: c]\n", "<<: {a: 1}\n",
    "a: {x: b:}\n", "a: - b\n", "a: b\n  c: d\n", "a: x\n\n  y\n", "a: [1, 2\n", "a: @x\n",
]


@pytest.mark.parametrize("text", CASES)
def test_cases_agree(text: str) -> None:
    check_text(text)


@pytest.mark.parametrize("text", REFUSED)
def test_refused_are_left_to_ruamel(text: str) -> None:
    with pytest.raises(yamlfast.Unsupported):
        yamlfast.compose(text, _yaml().resolver)


def test_refused_text_still_loads_or_fails_as_before(tmp_path: Path) -> None:
    """yamlio falls back to ruamel: refused-but-valid YAML loads, invalid YAML is located."""
    doc = yamlio.loads("a: &x [1, 2]\nb: *x\n", tmp_path / "f.yaml")
    assert doc.data == {"a": [1, 2], "b": [1, 2]}
    with pytest.raises(InputError) as exc:
        yamlio.loads("a: [1, 2\n", tmp_path / "g.yaml")
    assert exc.value.diagnostics[0].code == "yaml-syntax"


_word = st.text(alphabet="abcxyz_019", min_size=1, max_size=6)
_scalar = st.one_of(_word, st.sampled_from(["1", "-2.5", "true", "null", "$obj", "m.a:call",
                                            "'q t'", "\"dq\"", "a b", "1e3", "x#y"]))
_flow = st.recursive(_scalar, lambda inner: st.one_of(
    st.lists(inner, max_size=3).map(lambda xs: "[" + ", ".join(xs) + "]"),
    st.lists(st.tuples(_word, inner), max_size=3).map(
        lambda kv: "{" + ", ".join(f"{k}: {v}" for k, v in kv) + "}")), max_leaves=6)


def _block(depth: int) -> st.SearchStrategy[list[str]]:
    """Lines of a block node at indent 0 (re-indented by the caller)."""
    leaf = _flow.map(lambda v: [v])
    if depth == 0:
        return leaf

    def mapping(items: list[tuple[str, list[str]]]) -> list[str]:
        out: list[str] = []
        for key, lines in items:
            if len(lines) == 1 and not lines[0].startswith(("- ", "  ")) and ":" not in lines[0]:
                out.append(f"{key}: {lines[0]}")
            else:
                out.append(f"{key}:")
                out.extend("  " + ln for ln in lines)
        return out

    def sequence(items: list[list[str]]) -> list[str]:
        out: list[str] = []
        for lines in items:
            out.append("- " + lines[0])
            out.extend("  " + ln for ln in lines[1:])
        return out

    child = _block(depth - 1)
    return st.one_of(leaf,
                     st.lists(st.tuples(_word, child), min_size=1, max_size=3,
                              unique_by=lambda kv: kv[0]).map(mapping),
                     st.lists(child, min_size=1, max_size=3).map(sequence))


_GENERATED = {"derandomize": True, "deadline": None,
              "suppress_health_check": [HealthCheck.too_slow]}


@settings(max_examples=50, **_GENERATED)
@given(_block(3), st.sampled_from(["", " # c", "  "]))
def test_generated_documents_agree(lines: list[str], tail: str) -> None:
    check_text("\n".join(ln + tail for ln in lines) + "\n")


@pytest.mark.slow   # the default suite's 50 documents, and 250 more
@settings(max_examples=300, **_GENERATED)
@given(_block(3), st.sampled_from(["", " # c", "  "]))
def test_many_generated_documents_agree(lines: list[str], tail: str) -> None:
    check_text("\n".join(ln + tail for ln in lines) + "\n")
