"""Shared fixtures: each shipped scenario planned once per test session (real Fast
Downward, real OMPL, real PyBullet), into a bundle under a temporary directory."""

from __future__ import annotations

from pathlib import Path

import pytest
from refine_helpers import PROBLEMS, plan

from tasp_cli.refine.run import PlanReport


@pytest.fixture(scope="session")
def bundles(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("bundles")


@pytest.fixture(scope="session")
def spot(bundles: Path) -> PlanReport:
    return plan(PROBLEMS / "spot_erase_board.yaml", bundles / "spot")


@pytest.fixture(scope="session")
def bimanual(bundles: Path) -> PlanReport:
    return plan(PROBLEMS / "bimanual_peanut_butter.yaml", bundles / "bimanual")
