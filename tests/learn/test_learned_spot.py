"""The check of issue 19, end to end with the real planner and simulator: record
demonstrations of CloseDoor and Erase from perturbed, exploring simulations of the
Spot bundle, learn both envelopes, write them over the hand-written ones in a copy of
manifests/spot.yaml, then plan and simulate the Spot scenario with that copy.

Sizes: TASP_LEARN_RUNS recording simulations (default 10) and TASP_LEARN_SEEDS
perturbed check seeds (default 3); the issue's figures (200 runs, 20 seeds) come from
benchmarks/learn_envelope.py (docs/benchmarks.md: about 50 min wall with --jobs 2 on
the shared two cores; a recording run is 3-18 s CPU)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tasp_cli.bundle.reader import read_bundle
from tasp_cli.demos.io import read_demos
from tasp_cli.manifest.load import load_manifest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_learned_envelopes_plan_and_simulate_like_the_hand_written(tmp_path: Path) -> None:
    import sys

    sys.path.insert(0, str(ROOT))
    from benchmarks import learn_envelope as le

    runs = int(os.environ.get("TASP_LEARN_RUNS", "10"))
    seeds = int(os.environ.get("TASP_LEARN_SEEDS", "3"))
    hand = tmp_path / "hand"
    le.plan(le.PROBLEM, hand)
    demos = tmp_path / "demos.jsonl"
    le.record(hand, demos, runs)
    got = read_demos(demos)
    for skill in le.SKILLS:
        assert any(d.skill == skill and d.success for d in got), skill
    problem, fits = le.learned_copy(demos, tmp_path / "learned")
    manifest = load_manifest(problem.parent.parent / "manifests" / "spot.yaml").model
    for skill in le.SKILLS:
        env = manifest.skills[skill].envelope
        assert env is not None and env.initiation.tip is not None and env.sweep
        assert fits[skill]["demonstrations"] == sum(d.skill == skill for d in got)
        snippet = (tmp_path / "learned" / f"{skill}.envelope.yaml").read_text()
        assert snippet.startswith("# learned by tasp learn-envelope")
    # the hand-written envelopes are gone: what plans now is what was learned
    assert manifest.skills["Erase"].envelope.initiation.tip.tol.xyz != 0.01
    result = le.check(problem, tmp_path / "check", seeds, 0.02)
    assert result["plan_steps"] == [s.skill for s in read_bundle(hand).plan.steps]
    # the learned envelopes plan the same skills and execute: the success rate against
    # the hand-written envelopes is a figure of benchmarks/learn_envelope.py (20 seeds,
    # docs/demonstrations.md), not a bar for a 3-seed test
    assert result["goal_holds"] >= 1, result["failures"]
