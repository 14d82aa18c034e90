"""Stateful property: however writes are interrupted, the folder holds the old or the
new complete bundle, and a file the user adds is never deleted without --force.

An interrupt is a KeyboardInterrupt raised by a trace function at a chosen line event
inside the writer (``bundle/writer.py``, ``bundle/target.py``): any point between two
statements, as a Ctrl-C would land. Deterministic (derandomize) and bounded.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path
from types import FrameType
from typing import Any

import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, invariant, rule

from tasp_cli.bundle import target, writer
from tasp_cli.bundle.format import BundleInfo, Plan
from tasp_cli.errors import InputError

WATCHED = {writer.__file__, target.__file__}


def _write(folder: Path, seed: int, force: bool = False) -> None:
    info = BundleInfo(tasp_version="0", problem="p", status="solved", seed=seed)
    plan = Plan(problem="p", robot="r", seed=seed, steps=[])
    writer.write_bundle(folder, info, plan, {f"inputs/{i}.txt": bytes([seed % 256]) * i
                                             for i in range(1, 4)}, force=force)


def interrupted_at(k: int, fn: Any, *args: Any, **kwargs: Any) -> bool:
    """Run ``fn`` with a KeyboardInterrupt at the ``k``-th line event of the writer's
    modules; True if the interrupt fired (False: the call finished first)."""
    count = {"n": 0, "fired": False}

    def local(frame: FrameType, event: str, _arg: Any) -> Any:
        if event == "line" and not count["fired"]:
            count["n"] += 1
            if count["n"] == k:
                count["fired"] = True
                raise KeyboardInterrupt
        return local

    def glob(frame: FrameType, event: str, _arg: Any) -> Any:
        return local if frame.f_code.co_filename in WATCHED else None

    sys.settrace(glob)
    try:
        fn(*args, **kwargs)
    except KeyboardInterrupt:
        assert count["fired"]
    finally:
        sys.settrace(None)
    return bool(count["fired"])


def held(folder: Path) -> int:
    """The seed of the complete bundle in ``folder``: every listed file present with its
    hash (files the user added are allowed here; read_bundle would refuse them)."""
    found = target.contents(folder)
    assert found.is_bundle and not found.modified, found
    files = target.bundle_manifest(folder)
    assert files is not None and all((folder / rel).is_file() for rel in files)
    return int(json.loads((folder / "plan.json").read_text())["seed"])


class WriterMachine(RuleBasedStateMachine):
    def __init__(self) -> None:
        super().__init__()
        self.root = Path(tempfile.mkdtemp(prefix="tasp-stateful-"))
        self.folder = self.root / "B"
        self.seed: int | None = None          # the bundle the folder holds
        self.user_file: Path | None = None

    def teardown(self) -> None:
        shutil.rmtree(self.root, ignore_errors=True)

    def _outcome(self, new: int, force: bool) -> None:
        """After a write that may have been cut short: old or new, nothing else."""
        if self.user_file is not None and not force:
            assert self.user_file.exists()
        if self.folder.exists() and (self.folder / "bundle.json").exists():
            got = held(self.folder)
            assert got in (self.seed, new), (got, self.seed, new)
            self.seed = got
            if got == new and force:
                self.user_file = None
        else:
            assert self.seed is None, "the old bundle vanished"

    @rule(seed=st.integers(0, 1000))
    def write(self, seed: int) -> None:
        try:
            _write(self.folder, seed)
        except InputError:
            assert self.user_file is not None and self.user_file.exists()
            return
        self.seed = seed

    @rule(seed=st.integers(0, 1000), k=st.integers(1, 700), force=st.booleans())
    def interrupted_write(self, seed: int, k: int, force: bool) -> None:
        try:
            interrupted_at(k, _write, self.folder, seed, force)
        except InputError:
            assert self.user_file is not None and not force
        self._outcome(seed, force)

    @rule()
    def user_adds_a_file(self) -> None:
        if self.folder.is_dir() and self.seed is not None:
            self.user_file = self.folder / "inputs" / "mine.txt"
            self.user_file.write_text("the user's")

    @invariant()
    def old_or_new_complete_and_nothing_lost(self) -> None:
        if self.seed is not None:
            assert held(self.folder) == self.seed
        if self.user_file is not None:
            assert self.user_file.read_text() == "the user's"
        # temporary folders beside the bundle are removed, even when interrupted
        debris = [p.name for p in self.root.iterdir() if p.name != "B"]
        assert not debris, debris


TestWriter = pytest.mark.slow(WriterMachine.TestCase)
TestWriter.settings = settings(max_examples=60, stateful_step_count=12, deadline=None,
                               derandomize=True, database=None,
                               suppress_health_check=[HealthCheck.too_slow])
