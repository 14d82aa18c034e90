"""The repository explains itself: nothing in it points at files a clone does not have."""

from __future__ import annotations

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_nothing_points_outside_the_repository() -> None:
    """The team's design notes live beside the repository, not in it: a user's clone has
    docs/architecture.md and docs/refinement.md instead."""
    needles = ["../" + "shared", "DESIGN" + ".md"]
    found = []
    for needle in needles:
        out = subprocess.run(["git", "grep", "-n", "-F", needle], cwd=ROOT,
                             capture_output=True, text=True)
        assert out.returncode in (0, 1), out.stderr
        found += out.stdout.splitlines()
    assert found == []
