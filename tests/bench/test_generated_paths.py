"""Generated instances name the repository's files by relative paths: no file records
where the checkout was, and an instance still validates from where it was written."""

from __future__ import annotations

from pathlib import Path

import pytest
from bench_helpers import ROOT, family

from tasp_cli.manifest.load import load_problem


@pytest.mark.parametrize("name", ["rooms", "clutter", "packed"])
def test_no_absolute_paths(name: str, tmp_path: Path) -> None:
    mod = family(name)
    folder = tmp_path / "deep" / "er"
    folder.mkdir(parents=True)
    problem = mod.write(mod.SIZES[0], folder)
    for f in folder.iterdir():
        assert str(ROOT.resolve()) not in f.read_text(), f"{f.name} names the checkout"
    load_problem(problem)                       # resolves from where it was written
