"""Suggestions from what exists: "did you mean" ranked among the names declared in scope,
the declared names listed when nothing is close, and every error of a file in one run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from manifest_helpers import spot_variant

from tasp_cli.errors import ranked

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(("name", "pool", "want"), [
    ("movabel", ["movable", "object"], ["movable"]),       # a swap
    ("moveable", ["movable", "object"], ["movable"]),      # an insertion
    ("b2", ["b1", "c1", "e1"], ["b1"]),                    # short names: one edit
    ("Pick", ["pick", "place"], ["pick"]),                 # case alone
    ("stowed", ["stow", "zero"], ["stow"]),                # a short ending
    ("wipe_start", ["start", "end"], ["start"]),           # a short start
    ("fast-downwrd", ["fast-downward", "lama-first"], ["fast-downward"]),
    ("table", ["movable", "object"], []),                  # shares 'able', nothing more
    ("eraser", ["board", "drawer", "movable"], []),        # two edits in six letters
])
def test_ranked(name: str, pool: list[str], want: list[str]) -> None:
    assert ranked(name, pool) == want


def test_unknown_type_lists_the_manifests_types(tasp: Any, tmp_path: Path) -> None:
    outcome = tasp("validate", "--format", "json", spot_variant(tmp_path, "type: movable",
                                                              "type: eraser"))
    [d] = outcome.diagnostics
    assert d["message"] == ("unknown type 'eraser' (declared: 'board', 'cabinet', 'chest', "
                            "'door', 'location', 'movable', 'object', 'support')")


def test_far_name_suggests_nothing(tasp: Any, tmp_path: Path) -> None:
    outcome = tasp("validate", "--format", "json", spot_variant(tmp_path, "type: board",
                                                              "type: table"))
    [d] = outcome.diagnostics
    assert "did you mean" not in d["message"] and "'board'" in d["message"]


def test_schema_and_cross_reference_errors_together(tasp: Any, tmp_path: Path) -> None:
    """A misspelt key in one skill does not hide an unknown type in another; and the
    entry set aside is not reported again as unknown."""
    path = spot_variant(tmp_path, "type: board", "type: table")
    text = path.read_text().replace("  d1:\n", "  d1:\n    colour: red\n", 1)
    path.write_text(text)
    outcome = tasp("validate", "--format", "json", path)
    assert [d["code"] for d in outcome.diagnostics] == ["unknown-key", "unknown-name"]
    assert not any("'d1'" in d["message"] for d in outcome.diagnostics)
