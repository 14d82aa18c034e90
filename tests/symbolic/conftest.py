"""Fixtures for the task level: shipped and test problems, compiled fresh for each test.

Problems are loaded once per session (validation is the slow part) and compiled anew for
each test, because obstruction facts mutate a ``TaskProblem``. Helpers shared by the test
modules live in ``task_helpers.py`` (a unique module name: conftest modules of other test
folders would shadow an ``import conftest``).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from task_helpers import BIMANUAL, DATA, SPOT

from tasp_cli.manifest.load import LoadedProblem, load_problem
from tasp_cli.symbolic.task import TaskProblem


@pytest.fixture(scope="session")
def loaded() -> Callable[[Path], LoadedProblem]:
    cache: dict[Path, LoadedProblem] = {}

    def get(path: Path) -> LoadedProblem:
        if path not in cache:
            cache[path] = load_problem(path)
        return cache[path]

    return get


@pytest.fixture
def spot(loaded: Callable[[Path], LoadedProblem]) -> TaskProblem:
    return TaskProblem.from_loaded(loaded(SPOT))


@pytest.fixture
def bimanual(loaded: Callable[[Path], LoadedProblem]) -> TaskProblem:
    return TaskProblem.from_loaded(loaded(BIMANUAL))


@pytest.fixture
def variant(loaded: Callable[[Path], LoadedProblem]) -> Callable[..., TaskProblem]:
    def make(name: str, placements: bool | None = None) -> TaskProblem:
        return TaskProblem.from_loaded(loaded(DATA / f"{name}.yaml"), placements=placements)

    return make
