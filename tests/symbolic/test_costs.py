"""A skill's ``cost:`` is its action cost: the PDDL says so, and the planner minimises the
sum of costs (a cheap one-step Push beats Pick + Place; a costly one does not)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tasp_cli.cli import _run

REPO = Path(__file__).resolve().parents[2]
KUKA = REPO / "manifests" / "bench" / "kuka_cook.yaml"
MOVE = REPO / "tests" / "data" / "move_block.yaml"
PUSH = """
  Push:
    description: Slide the food from one region to another (no grasp).
    params: {obj: food, src: region, dst: region}
    cost: COST
    pre:
      - hand_empty()
      - on($obj, $src)
    effects:
      - not on($obj, $src)
      - on($obj, $dst)
    implementation: {class: motion_planned}
"""


def _with_push(tmp_path: Path, cost: str) -> Path:
    manifest = KUKA.read_text().replace("../../robots/", f"{REPO}/robots/")
    (tmp_path / "m.yaml").write_text(manifest.rstrip("\n") + "\n" + PUSH.replace("COST", cost))
    problem = tmp_path / "p.yaml"
    problem.write_text(MOVE.read_text().replace("../../manifests/bench/kuka_cook.yaml",
                                                "m.yaml"))
    return problem


def _plan(capsys: pytest.CaptureFixture[str], problem: Path, *extra: str) -> dict:
    capsys.readouterr()
    assert _run(["plan", "--task-only", "--format", "json", *extra, str(problem)]) == 0
    return json.loads(capsys.readouterr().out)["data"]


@pytest.mark.parametrize("planner", ["auto", "fd-opt"])   # the cost-optimal searches
def test_a_costly_skill_changes_the_plan(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                         planner: str) -> None:
    cheap = _plan(capsys, _with_push(tmp_path, "1"), "--planner", planner)
    assert [s["skill"] for s in cheap["plan"]] == ["Push"] and cheap["cost"] == 1
    costly = _plan(capsys, _with_push(tmp_path, "5"), "--planner", planner)
    assert [s["skill"] for s in costly["plan"]] == ["Pick", "Place"] and costly["cost"] == 2


def test_costs_reach_the_pddl(tmp_path: Path) -> None:
    assert _run(["compile", str(_with_push(tmp_path, "2.5")), "-o", str(tmp_path / "pddl")]) == 0
    domain = (tmp_path / "pddl" / "domain.pddl").read_text()
    push = domain[domain.index("(:action push"):]
    assert "(increase (total-cost) 25)" in push.split("(:action", 2)[1]   # scaled by 10
    pick = domain[domain.index("(:action pick"):]
    assert "(increase (total-cost) 10)" in pick.split("(:action", 2)[1]


def test_full_pipeline_refuses_an_unknown_planner(capsys: pytest.CaptureFixture[str],
                                                  tmp_path: Path) -> None:
    assert _run(["plan", str(MOVE), "-o", str(tmp_path / "b"), "--planner", "bogus"]) == 2
    assert "unknown planner 'bogus'" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()


def test_full_pipeline_uses_the_planner(capsys: pytest.CaptureFixture[str],
                                        tmp_path: Path) -> None:
    capsys.readouterr()
    assert _run(["plan", str(MOVE), "-o", str(tmp_path / "b"), "--planner", "lama-first",
                 "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)["data"]
    info = json.loads((tmp_path / "b" / "bundle.json").read_text())
    assert info["settings"]["planner"] == "lama-first" and data["length"] == 2
