"""Hostile input: each gets its own clear, located error and exit 2, never a hang or a traceback.

Each case asserts the diagnostic code and message (not a time): the loader's limits
(size cap before parsing, nesting depth while scanning, alias expansion before
building) are what make these fast, and the assertions pin that the right limit fired.
"""

from __future__ import annotations

import os
import random
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from tasp_cli.manifest.files import DEFAULT_MAX_BYTES
from tasp_cli.manifest.yamlscan import MAX_DEPTH

BOMB = "tasp: 1\na: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n" + "".join(
    f"{c}: &{c} [{', '.join([f'*{p}'] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi",
                                                                strict=True))


def _write(tmp: Path, name: str, content: str | bytes) -> Path:
    path = tmp / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return path


def _rng_bytes(n: int, seed: int) -> bytes:
    return random.Random(seed).randbytes(n)


# name -> (make file, expected code, text the message contains, expected line or None)
CASES: dict[str, tuple[Callable[[Path], Path], str, str, int | None]] = {
    "alias_bomb": (lambda t: _write(t, "bomb.yaml", BOMB), "too-large", "alias bomb", 7),
    "recursive_alias": (lambda t: _write(t, "rec.yaml", "tasp: 1\na: &a [1, *a]\n"),
                        "recursive-alias", "refers to a collection that contains it", 2),
    "deep_flow_lists": (lambda t: _write(t, "deep.yaml", "tasp: 1\nx: " + "[" * 10_000
                                         + "]" * 10_000 + "\n"),
                        "too-deep", f"deeper than {MAX_DEPTH} levels", 2),
    "deep_flow_maps": (lambda t: _write(t, "deep.yaml", "tasp: 1\nx: " + "{a: " * 10_000 + "1"
                                        + "}" * 10_000 + "\n"),
                       "too-deep", f"deeper than {MAX_DEPTH} levels", 2),
    "deep_block_lists": (lambda t: _write(t, "deep.yaml", "tasp: 1\nx:\n  " + "- " * 10_000
                                          + "leaf\n"),
                         "too-deep", f"deeper than {MAX_DEPTH} levels", 3),
    "deep_block_maps": (lambda t: _write(t, "deep.yaml", "tasp: 1\n" + "".join(
        " " * i + f"k{i}:\n" for i in range(200)) + " " * 200 + "v: 1\n"),
                        "too-deep", f"deeper than {MAX_DEPTH} levels", None),
    "binary_with_nul": (lambda t: _write(t, "bin.yaml", _rng_bytes(4096, 1) + b"\x00"),
                        "binary-file", "NUL bytes", None),
    "invalid_utf8": (lambda t: _write(t, "latin1.yaml", "tasp: 1\nname: café\n"
                                      .encode("latin-1")), "not-utf8", "not valid UTF-8", 2),
    "control_chars": (lambda t: _write(t, "ctrl.yaml", "tasp: 1\nname: a\x07b\n"),
                      "yaml-syntax", "U+0007 is not allowed", 2),
    "directory": (lambda t: (t / "dir.yaml").mkdir() or t / "dir.yaml", "not-a-file",
                  "is a directory", None),
    "missing_file": (lambda t: t / "nope.yaml", "file-not-found", "no such file", None),
    "python_object_tag": (lambda t: _write(t, "obj.yaml", "tasp: 1\nname: !!python/object/apply:"
                                           f"os.system ['touch {t / 'pwned'}']\n"),
                          "yaml-tag", "'!!python/object/apply:os.system' is not allowed", 2),
    "python_name_tag": (lambda t: _write(t, "name.yaml", "tasp: 1\nx: !!python/name:os.system "
                                         "''\n"), "yaml-tag", "is not allowed", 2),
    "unknown_tag": (lambda t: _write(t, "tag.yaml", "tasp: 1\nname: !vendor/thing {a: 1}\n"),
                    "yaml-tag", "'!vendor/thing' is not allowed", 2),
    "multiple_documents": (lambda t: _write(t, "multi.yaml", "tasp: 1\n---\ntasp: 1\n"),
                           "multiple-documents", "found several", 3),
    "empty_file": (lambda t: _write(t, "empty.yaml", ""), "empty-file", "file is empty", None),
    "only_comments": (lambda t: _write(t, "comment.yaml", "# nothing here\n"), "empty-file",
                      "file is empty", None),
    "top_level_list": (lambda t: _write(t, "list.yaml", "- tasp: 1\n- robot: {}\n"), "bad-type",
                       "expected a mapping at the top level", 1),
    "top_level_scalar": (lambda t: _write(t, "scalar.yaml", "just text\n"), "bad-type",
                         "expected a mapping at the top level", 1),
    "complex_key": (lambda t: _write(t, "key.yaml", "tasp: 1\n? [a, b]\n: c\n"), "yaml-syntax",
                    "mapping keys must be plain names", 2),
    "unclosed_flow": (lambda t: _write(t, "open.yaml", "tasp: 1\nx: [1, 2\n"), "yaml-syntax",
                      "invalid YAML", None),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_input(name: str, tmp_path: Path, tasp: Any) -> None:
    make, code, text, line = CASES[name]
    path = make(tmp_path)
    outcome = tasp("validate", "--format", "json", path)
    assert outcome.code == 2, outcome.err
    [diag] = outcome.diagnostics
    assert diag["code"] == code
    assert text in diag["message"]
    if line is not None:
        assert diag["line"] == line
    text_mode = tasp("validate", path)
    assert text_mode.code == 2
    assert text_mode.out == "", "text mode keeps stdout for data only"
    assert "Traceback" not in text_mode.err
    assert f"error: {diag['message']}" in text_mode.err
    assert not (tmp_path / "pwned").exists(), "a YAML tag must never run code"


def test_fifo_is_refused_without_reading(tmp_path: Path, tasp: Any) -> None:
    """Reading a FIFO would block forever: it is refused before any read."""
    if not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs on this platform")
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    outcome = tasp("validate", "--format", "json", fifo)
    assert outcome.code == 2
    assert [d["code"] for d in outcome.diagnostics] == ["not-a-file"]


def test_size_cap_from_environment(tmp_path: Path, tasp: Any,
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    path = _write(tmp_path, "big.yaml", "tasp: 1\n" + "# padding\n" * 50)
    monkeypatch.setenv("TASP_MAX_FILE_BYTES", "100")
    outcome = tasp("validate", "--format", "json", path)
    assert outcome.code == 2
    [diag] = outcome.diagnostics
    assert diag["code"] == "file-too-large"
    assert "over the 100-byte limit" in diag["message"]
    assert "TASP_MAX_FILE_BYTES" in diag["message"]


def test_default_size_cap_is_checked_before_reading(tmp_path: Path, tasp: Any,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """A sparse file just over the default cap: refused from its size, never read."""
    monkeypatch.delenv("TASP_MAX_FILE_BYTES", raising=False)
    path = tmp_path / "huge.yaml"
    with path.open("wb") as fh:
        fh.truncate(DEFAULT_MAX_BYTES + 1)
    outcome = tasp("validate", "--format", "json", path)
    assert outcome.code == 2
    [diag] = outcome.diagnostics
    assert diag["code"] == "file-too-large"
    assert f"{DEFAULT_MAX_BYTES}-byte limit" in diag["message"]
    assert 1 << 20 <= DEFAULT_MAX_BYTES <= 16 << 20, "the default cap is a few MB"


def test_random_bytes_never_crash(tmp_path: Path, tasp: Any) -> None:
    """Seeded random bytes without NUL: an encoding, syntax or schema error, never a crash."""
    for seed in range(20):
        raw = bytes(b for b in _rng_bytes(512, seed) if b)
        path = _write(tmp_path, f"r{seed}.yaml", raw)
        outcome = tasp("validate", "--format", "json", path)
        assert outcome.code == 2, outcome.err
        assert outcome.diagnostics
        assert "Traceback" not in outcome.err
