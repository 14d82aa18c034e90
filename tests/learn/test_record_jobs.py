"""benchmarks/learn_envelope.py records in parallel processes: each run writes its own
file and the files are joined in seed order, so the demonstrations are the bytes that
one `tasp simulate --record-demos` per seed, appended in order, writes."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_parallel_recording_is_the_sequential_recording(tmp_path: Path) -> None:
    sys.path.insert(0, str(ROOT))
    from benchmarks import learn_envelope as le
    from tasp_cli.simulate.run import simulate
    from tasp_cli.simulate.settings import Perturbation, SimulateRequest

    bundle = tmp_path / "bundle"
    le.plan(ROOT / "problems" / "bimanual_peanut_butter.yaml", bundle)
    seeds = (5, 6)
    one = tmp_path / "one.jsonl"
    for seed in seeds:   # what the CLI does: one run after the other, appended
        simulate(SimulateRequest(bundle, seed=seed, perturbation=Perturbation.from_sigma(0.01),
                                 record_demos=one, explore=0.01))
    two = tmp_path / "two.jsonl"
    rec = le.record(bundle, two, len(seeds), perturb=0.01, explore=0.01, skills=(),
                    first_seed=seeds[0], jobs=2)
    assert rec["simulations"] == 2 and rec["cpu_s"] > 0
    assert two.read_bytes() == one.read_bytes()
    assert len(list((tmp_path / "two.runs").glob("*/*.jsonl"))) == 2   # kept for a rerun
