"""benchmarks/checker.py runs and measures what it says (the 0.8 ratio itself is checked
by running the benchmark, not here: a loaded test machine makes timings noisy)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_benchmark_measures_both_loops_on_the_same_configurations() -> None:
    spec = importlib.util.spec_from_file_location("bench_checker", ROOT / "benchmarks" /
                                                  "checker.py")
    assert spec and spec.loader
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    r = bench.measure_robot("spot", n=300, seed=1, rounds=1)
    assert r["checker_checks_per_s"] > 0 and r["raw_checks_per_s"] > 0
    # the ratio is of the unrounded rates; the rates are reported rounded
    assert r["checker_to_raw_ratio"] == pytest.approx(
        r["checker_checks_per_s"] / r["raw_checks_per_s"], abs=2e-3)
    assert r["agreement"] == 1.0          # same verdicts on every configuration
    assert 0.05 < r["valid_fraction"] < 0.95
    assert r["held"] == "e1" and r["dof"] == 9
