"""``tasp compile`` and ``tasp plan --task-only``: files, stdout, exit codes (docs/cli.md).

In-process through ``cli._run`` (fast), plus one real subprocess to check that nothing but
the plan reaches stdout (no credits banner, no Fast Downward output).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from task_helpers import BIMANUAL, DATA, SPOT

from tasp_cli.cli import _run


def test_compile_writes_domain_and_problem(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["compile", str(SPOT), "-o", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out.split()
    assert out == [str(tmp_path / "out" / "domain.pddl"), str(tmp_path / "out" / "problem.pddl")]
    domain = Path(out[0]).read_text()
    assert "(:action goto_via_d1_open" in domain and "(state_open d1)" in domain
    assert "(robot_at p_start)" in Path(out[1]).read_text()


def test_compile_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["compile", str(BIMANUAL), "-o", str(tmp_path), "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)["data"]
    assert data["actions"] == 4 and Path(data["domain"]).is_file()


def test_plan_text_is_one_step_a_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["plan", "--task-only", str(SPOT)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "GoTo(p_d1_a)" and lines[-1] == "Erase(b1, e1, p_b1)"
    assert len(lines) == 7


def test_plan_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["plan", "--task-only", str(BIMANUAL), "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)["data"]
    assert data["status"] == "solved" and data["length"] == 5
    assert data["plan"][0] == {"step": 1, "skill": "Grasp", "args": ["j0", "right"],
                               "pddl": "grasp j0 right"}
    assert data["stats"]["planner"] == "auto" and data["stats"]["calls"] == 1


def test_plan_json_keeps_hidden_symbols_apart(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["plan", "--task-only", str(SPOT), "--format", "json"]) == 0
    first = json.loads(capsys.readouterr().out)["data"]["plan"][0]
    assert first == {"step": 1, "skill": "GoTo", "args": ["p_d1_a"], "symbols": {"from": "p_start"},
                     "pddl": "goto p_d1_a p_start"}


def test_unreachable_goal_exits_3_naming_the_literal(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["plan", "--task-only", str(DATA / "spot_unreachable.yaml")]) == 3
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "near(p_f1, c1)" in captured.err and "no skill achieves" in captured.err


def test_time_limit_exits_5(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["plan", "--task-only", "--time-limit", "0.001", str(SPOT)]) == 5
    captured = capsys.readouterr()
    assert captured.out == "" and "time limit of 0.001 s reached" in captured.err


def test_unknown_planner_lists_the_installed_ones(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["plan", "--task-only", "--planner", "fast-downwrd", str(SPOT)]) == 2
    err = capsys.readouterr().err
    assert "unknown planner 'fast-downwrd'" in err and "lama-first" in err


@pytest.mark.slow   # a fresh process and the optimal planner; the text is tested in-process above
def test_stdout_carries_only_the_plan() -> None:
    run = subprocess.run([sys.executable, "-m", "tasp_cli.cli", "plan", "--task-only",
                          "--planner", "fast-downward-opt", str(BIMANUAL)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines() == ["Grasp(j0, right)", "Open(j0, right, left)",
                                       "Grasp(k0, left)", "Scoop(k0, j0, left)",
                                       "Spread(k0, b0, left)"]
