"""benchmarks/run_all.py runs real planning processes and reports what it measured.

Figures are never asserted (they depend on the machine); what is checked is that the
harness runs the real CLI, records every field the issue asks for, fits the slope it
says it fits, and writes its JSON.
"""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _load(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"bench_{name}", ROOT / "benchmarks" /
                                                  f"{name}.py")
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def test_loglog_slope_recovers_the_exponent() -> None:
    run_all = _load("run_all")
    pts = [(x, 0.3 * x ** 1.5) for x in (1, 2, 4, 8)]
    assert math.isclose(run_all.loglog_slope(pts), 1.5, abs_tol=1e-3)
    assert run_all.loglog_slope([(2, 1.0)]) is None
    assert run_all.loglog_slope([(1, 1.0), (2, None)]) is None


@pytest.mark.slow
def test_one_problem_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run_all = _load("run_all")
    out = tmp_path / "bench.json"
    assert run_all.main(["--only", "bimanual_peanut_butter", "--seeds", "1",
                         "--startup-reps", "1", "--out", str(out)]) == 0
    report = json.loads(out.read_text())
    (prob,) = report["problems"]
    assert prob["runs"] == 1 and prob["solved"] == 1, prob["errors"]
    run = prob["per_run"][0]
    for key in ("wall_s", "peak_rss_mib", "steps", "task_plans", "facts", "phases_s",
                "planning_s", "startup_s"):
        assert key in run
    assert 0 < run["planning_s"] < run["wall_s"]
    assert run["peak_rss_mib"] > 20  # the process tree really ran (python + pybullet)
    assert set(report["startup"]) == {"version", "validate_spot"}
    table = capsys.readouterr().out
    assert "bimanual_peanut_butter" in table and "start-up validate_spot" in table


def test_unknown_names_are_refused() -> None:
    run_all = _load("run_all")
    with pytest.raises(SystemExit) as exc:
        run_all.main(["--only", "kuka_cok"])
    assert exc.value.code == 2


def test_an_unsolved_instance_fails_the_run(capsys: pytest.CaptureFixture[str]) -> None:
    """Figures are not asserted, but an instance that no longer solves fails the run."""
    run_all = _load("run_all")
    row = {"name": "x", "runs": 2, "solved": 1, "errors": ["no task plan"]}
    assert run_all.unsolved_exit({"problems": [row], "families": []}) == 1
    assert "UNSOLVED x: 1 of 2 run(s) failed: no task plan" in capsys.readouterr().err
    ok = {**row, "solved": 2, "errors": []}
    family = {"members": [ok]}
    assert run_all.unsolved_exit({"problems": [ok], "families": [family]}) == 0


def test_every_script_has_a_smoke_entry() -> None:
    """benchmarks/smoke.py (run by CI) covers every script, so none can rot unseen."""
    smoke = _load("smoke")
    scripts = {p.name for p in (ROOT / "benchmarks").glob("*.py")}
    assert scripts == set(smoke.SMOKE) | smoke.ELSEWHERE
    assert smoke.main(["--only", "families.py"]) == 0
