"""Worlds for the motion tests: the shipped problems, set up as refinement would."""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from tasp_cli.manifest.load import LoadedProblem, load_problem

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
def spot(spot_lp: LoadedProblem) -> Iterator[object]:
    from tasp_cli.world.scene import World

    with World.from_problem(spot_lp) as w:
        yield w


@pytest.fixture
def bimanual(bimanual_lp: LoadedProblem) -> Iterator[object]:
    from tasp_cli.world.scene import World

    with World.from_problem(bimanual_lp) as w:
        yield w


def _densely_free(world, joints, path: np.ndarray, step: float) -> bool:
    """Every state of the path at resolution ``step`` is free, by the world's checker
    (not the planner's callables): the independent re-check of the tests."""
    from tasp_cli.motion.space import JointSpace

    lo, hi = world.joint_limits(list(joints))
    kind = "se2" if len(joints) == 3 and joints[2].endswith("yaw") else "vector"
    space = JointSpace(tuple(joints), lo, hi, kind)
    for a, b in itertools.pairwise(path):
        n = space.segment_count(a, b, step)
        for q in space.interpolate(a, b, np.arange(n + 1) / n):
            if not world.checker.is_valid(list(joints), q):
                return False
    return True


@pytest.fixture
def densely_free():
    """The independent dense re-check, as a fixture (test modules are not a package)."""
    return _densely_free
