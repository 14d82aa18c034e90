"""Generated instances name the repository's files by relative paths: no file records
where the checkout was, and an instance still validates from where it was written."""

from __future__ import annotations

from pathlib import Path

import pytest
from bench_helpers import ROOT, family

from tasp_cli.manifest.load import load_problem


@pytest.mark.parametrize("name", ["rooms", "clutter", "packed", "pr2like"])
def test_no_absolute_paths(name: str, tmp_path: Path) -> None:
    mod = family(name)
    folder = tmp_path / "deep" / "er"
    folder.mkdir(parents=True)
    problem = mod.write(mod.SIZES[0], folder)
    paths = [line.split("$schema=" if "$schema=" in line else ":", 1)[1].strip()
             for f in folder.iterdir() for line in f.read_text().splitlines()
             if "$schema=" in line or line.strip().startswith(("manifest:", "urdf:"))]
    assert paths and not [p for p in paths if Path(p).is_absolute()], paths
    assert not any(str(ROOT.resolve()) in p for p in paths if not p.startswith(".."))
    load_problem(problem)                       # resolves from where it was written
