"""`tasp simulate --record-demos` and `--explore` (issue 19): one demonstration per
executed skill with the true start and end poses, the sweep while the black box runs;
recording leaves the run as it was; exploration is seeded and moves the starts."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tasp_cli.bundle.reader import read_bundle
from tasp_cli.cli import _run
from tasp_cli.demos.io import read_demos
from tasp_cli.simulate.run import simulate
from tasp_cli.simulate.settings import SimulateRequest
from tasp_cli.world.transforms import as_pose, compose, invert, rpy_to_quat


@pytest.mark.slow
def test_every_executed_skill_is_recorded(bimanual_bundle: Path, tmp_path: Path) -> None:
    demos = tmp_path / "d.jsonl"
    report = simulate(SimulateRequest(bimanual_bundle, record_demos=demos))
    assert report.success, report.summary()
    got = read_demos(demos)
    steps = read_bundle(bimanual_bundle).plan.steps
    assert report.demos == len(got) == len(steps)
    m = None
    for d, st in zip(got, steps, strict=True):
        assert d.skill == st.skill and list(d.args.values()) == st.args and d.success
        assert d.source["step"] == st.index + 1
        if m is None:
            from tasp_cli.simulate.run import load_inputs

            m = load_inputs(read_bundle(bimanual_bundle)).manifest.model
        named = set(m.skills[st.skill].params)
        assert {o.name for o in d.start.objects} <= set(d.args.values())
        assert named == set(d.args)
        # a termination relative to the initiation: the recorded end tip, seen from the
        # recorded start tip, is where the envelope says (the runner checks it in the
        # frame of the step's first initiation target: its group, and its tool if any)
        first = next((t for t in st.targets if t.kind == "tip"
                      and t.relative_to != "initiation"), None)
        for t in st.targets:
            if (t.kind != "tip" or t.relative_to != "initiation" or first is None
                    or first.tool or t.group != first.group):
                continue
            a, b = d.start.tip(t.group or "arm"), d.end.tip(t.group or "arm")
            assert a is not None and b is not None
            rel = compose(invert(as_pose(a.xyz, a.quat)), as_pose(b.xyz, b.quat))
            want = as_pose(t.xyz, rpy_to_quat(t.rpy))
            assert np.linalg.norm(rel[0] - want[0]) <= t.tol_xyz + 1e-3
    assert any(len(d.sweep) > 5 for d in got)
    assert all(s.t >= 0 for d in got for s in d.sweep)
    # appending: a second run adds its records after the first's
    simulate(SimulateRequest(bimanual_bundle, record_demos=demos, seed=1))
    assert len(read_demos(demos)) == 2 * len(got)


def test_bad_demo_options_are_exit_2_before_running(capsys: pytest.CaptureFixture[str],
                                                    bimanual_bundle: Path,
                                                    tmp_path: Path) -> None:
    code = _run(["simulate", str(bimanual_bundle), "--record-demos", str(tmp_path / "d.txt")])
    err = capsys.readouterr().err
    assert code == 2 and "not '.txt'" in err
    code = _run(["simulate", str(bimanual_bundle), "--explore", "0.01", "--explore-skill",
                 "Grab"])
    err = capsys.readouterr().err
    assert code == 2 and "--explore-skill Grab" in err and "'Grasp'" in err   # listed
    assert not (tmp_path / "d.txt").exists()


@pytest.mark.slow
def test_recording_changes_nothing_and_exploring_is_seeded(bimanual_bundle: Path,
                                                           tmp_path: Path) -> None:
    plain = simulate(SimulateRequest(bimanual_bundle, seed=3))
    rec = simulate(SimulateRequest(bimanual_bundle, seed=3, record_demos=tmp_path / "a.jsonl"))
    strip = [{k: v for k, v in s.to_json().items() if k != "wall_s"} for s in plain.steps]
    assert strip == [{k: v for k, v in s.to_json().items() if k != "wall_s"}
                     for s in rec.steps]
    for name in ("b.jsonl", "c.jsonl"):
        simulate(SimulateRequest(bimanual_bundle, seed=4, record_demos=tmp_path / name,
                                 explore=0.01))
    b, c = (tmp_path / "b.jsonl").read_text(), (tmp_path / "c.jsonl").read_text()
    assert b == c                                   # same seed, same demonstrations
    nominal = read_demos(tmp_path / "a.jsonl")
    explored = read_demos(tmp_path / "b.jsonl")
    moved = [np.linalg.norm(np.subtract(x.start.tips[0].xyz, y.start.tips[0].xyz))
             for x, y in zip(nominal, explored, strict=False) if x.skill == y.skill]
    assert max(moved) > 0.003
    assert json.loads(b.splitlines()[0])["source"]["explore"] == 0.01
