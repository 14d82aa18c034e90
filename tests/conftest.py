"""Fixtures every test folder may use: the shipped problems, loaded once per session.

Folders give `spot` and `bimanual` their own meaning (a world in tests/world and
tests/motion, a task problem in tests/symbolic, a planned bundle in tests/refine), so
only the loaded problems live here; `tests/worlds.py` opens a world on them.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tasp_cli.manifest.load import LoadedProblem, load_problem

ROOT = Path(__file__).resolve().parents[1]
SPOT = ROOT / "problems" / "spot_erase_board.yaml"
BIMANUAL = ROOT / "problems" / "bimanual_peanut_butter.yaml"


@pytest.fixture(scope="session")
def spot_lp() -> LoadedProblem:
    return load_problem(SPOT)


@pytest.fixture(scope="session")
def bimanual_lp() -> LoadedProblem:
    return load_problem(BIMANUAL)


KUKA = ROOT / "problems" / "bench" / "kuka_cook.yaml"


@pytest.fixture(scope="session")
def kuka_bundle(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """problems/bench/kuka_cook.yaml planned once (seed 0, ~1 s); copy it to change it."""
    from tasp_cli.refine.run import PlanRequest, run
    from tasp_cli.refine.settings import RefineSettings

    out = tmp_path_factory.mktemp("kuka_bundle") / "kuka"
    return run(PlanRequest(problem=KUKA, out=out, settings=RefineSettings(seed=0))).bundle
