"""Opening a PyBullet world on a loaded problem, for the fixtures of several folders.

A module of its own (tests/ is on sys.path through the root conftest): `import conftest`
would find the importing folder's own conftest first.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from tasp_cli.manifest.load import LoadedProblem


def open_world(lp: LoadedProblem) -> Iterator[Any]:
    """A fresh world (DIRECT) on `lp`, closed after the test."""
    from tasp_cli.world.scene import World

    with World.from_problem(lp) as w:
        yield w
