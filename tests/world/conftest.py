"""Shared fixtures: the shipped problems, loaded once, and a fresh world per test."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from tasp_cli.manifest.load import LoadedProblem, load_problem
from tasp_cli.world.scene import World

ROOT = Path(__file__).resolve().parents[2]
SPOT = ROOT / "problems" / "spot_erase_board.yaml"
BIMANUAL = ROOT / "problems" / "bimanual_peanut_butter.yaml"


@pytest.fixture(scope="session")
def spot_lp() -> LoadedProblem:
    return load_problem(SPOT)


@pytest.fixture(scope="session")
def bimanual_lp() -> LoadedProblem:
    return load_problem(BIMANUAL)


@pytest.fixture
def spot(spot_lp: LoadedProblem) -> Iterator[World]:
    with World.from_problem(spot_lp) as w:
        yield w


@pytest.fixture
def bimanual(bimanual_lp: LoadedProblem) -> Iterator[World]:
    with World.from_problem(bimanual_lp) as w:
        yield w
