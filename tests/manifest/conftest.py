"""A CLI runner shared by the manifest-language tests.

Validation runs through ``tasp_cli.cli._run`` (the function ``main`` wraps), so the
tests see exactly what a user sees: exit code, stdout (data only) and stderr.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import pytest


@dataclass
class Outcome:
    code: int
    out: str
    err: str

    @property
    def diagnostics(self) -> list[dict[str, Any]]:
        """The diagnostics of the result document printed by ``--format json``."""
        data = json.loads(self.out)
        assert isinstance(data, dict) and data["command"] == "validate"
        assert data["exit_code"] == self.code
        return data["diagnostics"]


@pytest.fixture
def tasp(capsys: pytest.CaptureFixture[str]) -> Any:
    """Run ``tasp ARGS...`` in-process and capture exit code, stdout and stderr."""
    from tasp_cli.cli import _run

    def run(*args: object) -> Outcome:
        capsys.readouterr()
        code = _run([str(a) for a in args])
        captured = capsys.readouterr()
        return Outcome(code, captured.out, captured.err)

    return run
