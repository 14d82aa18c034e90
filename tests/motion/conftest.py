"""Worlds for the motion tests (the shipped problems, loaded in tests/conftest.py) and the
independent dense re-check of a path."""

from __future__ import annotations

import itertools
from collections.abc import Iterator

import numpy as np
import pytest
from worlds import open_world

from tasp_cli.manifest.load import LoadedProblem


@pytest.fixture
def spot(spot_lp: LoadedProblem) -> Iterator[object]:
    yield from open_world(spot_lp)


@pytest.fixture
def bimanual(bimanual_lp: LoadedProblem) -> Iterator[object]:
    yield from open_world(bimanual_lp)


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
