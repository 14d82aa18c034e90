"""A fresh world per test on the shipped problems (loaded once, in tests/conftest.py)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from worlds import open_world

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.world.scene import World


@pytest.fixture
def spot(spot_lp: LoadedProblem) -> Iterator[World]:
    yield from open_world(spot_lp)


@pytest.fixture
def bimanual(bimanual_lp: LoadedProblem) -> Iterator[World]:
    yield from open_world(bimanual_lp)
