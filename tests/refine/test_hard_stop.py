"""The time limit's hard stop (tasp_cli/hardstop.py) as a user meets it: a whole process
exits 5 with its message, leaves no bundle, no scratch folder and no planner process.
Its timing is measured by benchmarks/time_limit.py, not asserted here."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tasp_cli.hardstop import limit_from_argv as _time_limit_arg

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("limit", ["0", "0.5"])
def test_a_whole_process_stops_at_the_limit(tmp_path: Path, limit: str) -> None:
    out = tmp_path / "never"
    proc = subprocess.Popen([sys.executable, "-m", "tasp_cli.cli", "plan",
                             str(REPO / "problems" / "spot_erase_board.yaml"), "-o", str(out),
                             "--time-limit", limit], cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 5, stderr
    assert "time limit" in stderr and stdout == ""
    assert list(tmp_path.iterdir()) == []          # no bundle, no .partial folder
    try:
        os.killpg(proc.pid, 0)
        alive = True
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        alive = False
    assert not alive, "a planner process outlived tasp"


def test_the_limit_is_read_before_typer() -> None:
    assert _time_limit_arg(["plan", "p.yaml", "--time-limit", "2.5"]) == 2.5
    assert _time_limit_arg(["plan", "p.yaml", "--time-limit=1"]) == 1.0
    assert _time_limit_arg(["plan", "p.yaml", "--time-limit", "nan"]) is None
    assert _time_limit_arg(["plan", "p.yaml", "--time-limit", "inf"]) is None
    assert _time_limit_arg(["validate", "--time-limit", "1"]) is None
    assert _time_limit_arg(["plan", "p.yaml"]) is None
