"""tasp batch on the local pool, with real planning and simulation of kuka_cook (~1 s an
item alone): the table, resumption, isolation of a killed or starved item, Ctrl-C."""

from __future__ import annotations

import hashlib
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from batch_helpers import KUKA, PACKED, REPO, batch, processes_mentioning, tables

from tasp_cli.batch.table import COLUMNS


def test_plans_simulates_writes_one_table_and_resumes(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(REPO)  # the short form's paths are relative to the working directory
    run = tmp_path / "run"
    code, report, err = batch(capsys, KUKA.relative_to(REPO), "--seeds", "0-1",
                              "--perturb", "0.01", "-j", "2", "-o", run)
    assert code == 0, err
    assert report is not None and report["counts"] == {"ok": 2}
    assert (report["items"], report["ran"], report["skipped"]) == (2, 2, 0)
    assert "[2/2] ok: " in err and "problem" in err and "median wall s" in err
    rows = tables(run)
    assert [(r["problem"], r["seed"]) for r in rows] == [
        ("problems/bench/kuka_cook.yaml", 0), ("problems/bench/kuka_cook.yaml", 1)]
    for row in rows:
        assert set(row) == set(COLUMNS)
        assert (row["status"], row["exit_code"], row["error"]) == ("ok", 0, None)
        assert (row["problem_name"], row["steps"], row["task_plans"]) == ("kuka_cook", 6, 1)
        assert row["facts"] == 0 and row["phases_s"]["task_planning"] > 0
        assert row["cpu_s"] > 0.3 and 50 < row["peak_rss_mib"] < 2000
        assert json.loads(row["options"]) == {"plan": {}, "simulate": {"perturb": [0.01]}}
        [sim] = row["simulate"]
        assert (sim["perturb"], sim["status"], sim["exit_code"]) == (0.01, "success", 0)
        bundle = run / row["bundle"]
        files = json.loads((bundle / "bundle.json").read_text())["files"]
        assert row["bundle_hash"] == hashlib.sha256(json.dumps(
            files, sort_keys=True, separators=(",", ":")).encode()).hexdigest()
        assert (run / "logs" / bundle.name / "plan.log").is_file()
    assert rows[0]["bundle_hash"] != rows[1]["bundle_hash"]
    code, report, err = batch(capsys, KUKA.relative_to(REPO), "--seeds", "0-1",
                              "--perturb", "0.01", "-o", run)
    assert code == 0, err
    assert report is not None and (report["ran"], report["skipped"]) == (0, 2)
    assert tables(run) == rows, "a resumed run keeps the rows it did not re-run"


@pytest.mark.slow   # three item processes, one killed at its timeout
def test_a_killed_or_starved_item_does_not_stop_the_others(tmp_path: Path, capsys:
                                                           pytest.CaptureFixture[str]
                                                           ) -> None:
    """packed_blocks takes seconds to plan and is killed at its 1.5 s timeout; a process
    capped at 100 MiB of address space dies loading numpy; kuka_cook plans meanwhile.
    Then --retry-failed re-runs only the two failures (limits are not in the key)."""
    spec = tmp_path / "spec.yaml"
    text = (f"tasp: 1\nproblems:\n  - {KUKA}\n  - path: {PACKED}\n    limits: {{timeout: 1.5}}\n"
            f"  - path: {KUKA}\n    seeds: [1]\n    limits: {{memory_mib: 100}}\n")
    spec.write_text(text)
    run = tmp_path / "run"
    code, report, err = batch(capsys, spec, "-j", "2", "-o", run)
    assert code == 4, err
    assert report is not None and report["counts"] == {"ok": 1, "killed": 1,
                                                       "internal_error": 1}
    by = {(Path(r["problem"]).name, r["seed"]): r for r in tables(run)}
    killed = by[("packed_blocks.yaml", 0)]
    assert killed["error"] == "killed by the batch after its 1.5 s timeout"
    assert killed["exit_code"] == -signal.SIGKILL and killed["wall_s"] < 3.0
    assert killed["bundle"] is None and killed["steps"] is None
    starved = by[("kuka_cook.yaml", 1)]
    assert starved["exit_code"] == 1 and starved["error"]
    assert by[("kuka_cook.yaml", 0)]["status"] == "ok"
    assert not processes_mentioning(str(run)), "every item's process tree is gone"
    spec.write_text(text.replace("memory_mib: 100", "memory_mib: 4096"))
    code, report, err = batch(capsys, spec, "-j", "2", "-o", run, "--retry-failed")
    assert report is not None and (report["ran"], report["skipped"]) == (2, 1), err
    assert report["counts"] == {"ok": 2, "killed": 1}
    assert not list((run / "bundles").glob(".*.partial"))


@pytest.mark.slow
def test_ctrl_c_keeps_finished_rows_and_the_next_run_resumes(tmp_path: Path) -> None:
    run = tmp_path / "run"
    cmd = [sys.executable, "-m", "tasp_cli.cli", "batch", str(KUKA), "--seeds", "0-2",
           "-j", "1", "-o", str(run)]
    # As a terminal's Ctrl-C finds it: a shell that started pytest in the background
    # (nohup, `&`) makes its children ignore SIGINT, and Python keeps an ignored SIGINT.
    proc = subprocess.Popen(cmd, cwd=REPO, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    journal = run / "results.jsonl"
    deadline = time.monotonic() + 120
    while not (journal.exists() and journal.stat().st_size) and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(0.5)  # the second item's planning process is running now
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted (run again to resume)" in err and "Traceback" not in err
    [first] = [json.loads(line) for line in journal.read_text().splitlines()]
    assert first["seed"] == 0 and first["status"] == "ok"
    assert not processes_mentioning(str(run))
    assert (run / "results.parquet").is_file()
    done = subprocess.run([*cmd, "--format", "json"], cwd=REPO, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)["data"]
    assert (report["ran"], report["skipped"], report["counts"]) == (2, 1, {"ok": 3})
    assert tables(run)[0] == first, "the finished row was not re-run"
