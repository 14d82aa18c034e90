"""Shared fixtures: the shipped scenarios planned once per session (real planner),
into bundles under a temporary directory."""

from __future__ import annotations

from pathlib import Path

import pytest
from sim_helpers import PROBLEMS, plan


@pytest.fixture(scope="session")
def spot_bundle(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return plan(PROBLEMS / "spot_erase_board.yaml", tmp_path_factory.mktemp("spot") / "b")


@pytest.fixture(scope="session")
def bimanual_bundle(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return plan(PROBLEMS / "bimanual_peanut_butter.yaml",
                tmp_path_factory.mktemp("bimanual") / "b")
