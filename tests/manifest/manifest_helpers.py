"""Helpers shared by the manifest tests."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def spot_variant(tmp_path: Path, old: str, new: str) -> Path:
    """The Spot problem with one text edit, written to tmp_path with absolute paths to
    the repository's manifests and robots (so the copy validates where it stands)."""
    text = (REPO / "problems" / "spot_erase_board.yaml").read_text()
    assert old in text
    text = text.replace(old, new).replace("../manifests/", f"{REPO}/manifests/")
    path = tmp_path / "p.yaml"
    path.write_text(text.replace("../robots/", f"{REPO}/robots/"))
    return path
