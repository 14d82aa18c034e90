"""The Spot scenario planned once per session for the viewer's browser tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from tasp_cli.refine.run import PlanRequest, run
from tasp_cli.refine.settings import RefineSettings

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def spot_bundle(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("spot") / "b"
    return run(PlanRequest(problem=REPO / "problems" / "spot_erase_board.yaml", out=out,
                           settings=RefineSettings(seed=0))).bundle
