"""The paper's scenarios, planned end to end: what the issue says they must show."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from refine_helpers import PROBLEMS, RENAMES, plan, renamed_spot

from tasp_cli.errors import RefinementError
from tasp_cli.refine.run import PlanReport

pytestmark = pytest.mark.slow


def steps(report: PlanReport) -> list[tuple[str, tuple[str, ...]]]:
    return [(s["skill"], tuple(s["args"])) for s in report.summary["plan"]]


def find(plan_: list[tuple[str, tuple[str, ...]]], skill: str, *args: str, start: int = 0
         ) -> int:
    for i in range(start, len(plan_)):
        if plan_[i][0] == skill and plan_[i][1][: len(args)] == args:
            return i
    raise AssertionError(f"{skill}{args} not found after step {start} in {plan_}")


def check_spot_structure(p: list[tuple[str, tuple[str, ...]]], n: dict[str, str]) -> None:
    drawer = find(p, "OpenDrawer", n["c1"])
    door = find(p, "OpenDoor", n["d1"])
    pick1 = find(p, "Pick", n["e1"], start=max(drawer, door))
    place = find(p, "Place", n["e1"], n["f1"], start=pick1)
    close = find(p, "CloseDoor", n["d1"], start=place)
    pick2 = find(p, "Pick", n["e1"], start=close)
    find(p, "Erase", n["b1"], start=pick2)
    assert len(p) <= 14


def test_spot_discovers_that_the_open_door_blocks_the_board(spot: PlanReport) -> None:
    check_spot_structure(steps(spot), {k: k for k in RENAMES})
    facts = spot.summary["facts"]
    assert [(f["obstructer"], f["state"], f["skill"]) for f in facts] == [
        ("d1", "open", "Erase")]
    prov = facts[0]["provenance"]
    assert prov["plan"] and "Erase(b1, e1, p_b1)" in prov["plan"]
    assert prov["plan"][facts[0]["found_at_step"] - 1].startswith("Erase(b1")  # 1-based
    assert "d1" in prov["contacts"]
    [stored] = json.loads((spot.bundle / "facts.json").read_text())
    assert stored["provenance"]["step"] == facts[0]["found_at_step"] - 1     # 0-based index
    assert {**stored, "provenance": {k: v for k, v in stored["provenance"].items()
                                     if k != "step"}} == {k: v for k, v in facts[0].items()
                                                          if k != "found_at_step"}


def test_spot_without_learning_cannot_be_refined(tmp_path: Path) -> None:
    with pytest.raises(RefinementError) as exc:
        plan(PROBLEMS / "spot_erase_board.yaml", tmp_path / "out", learning=False)
    assert exc.value.exit_code == 4
    msg = str(exc.value)
    assert "Erase(b1" in msg and "d1" in msg
    assert not (tmp_path / "out").exists()


def test_board_out_of_the_swing_needs_no_detour(tmp_path: Path) -> None:
    r = plan(PROBLEMS / "spot_board_clear.yaml", tmp_path / "clear")
    p = steps(r)
    assert not [s for s in p if s[0] == "CloseDoor"]
    assert len([s for s in p if s[0] == "Pick"]) == 1
    assert r.summary["facts"] == []
    find(p, "Erase", "b1")


def test_renamed_problem_plans_to_the_same_structure(tmp_path: Path) -> None:
    r = plan(renamed_spot(tmp_path), tmp_path / "renamed")
    check_spot_structure(steps(r), RENAMES)
    assert [f["obstructer"] for f in r.summary["facts"]] == [RENAMES["d1"]]


def test_bimanual_plan_and_the_reach_across(bimanual: PlanReport) -> None:
    p = steps(bimanual)
    assert [s[0] for s in p] == ["Grasp", "Open", "Grasp", "Scoop", "Spread"]
    holder = p[0][1][1]
    assert p[0][1][0] == "j0" and p[1][1][0] == "j0"
    assert p[2][1][0] == "k0" and p[2][1][1] != holder          # the free hand
    assert p[3][1][:2] == ("k0", "j0") and p[4][1][:2] == ("k0", "b0")


def test_same_seed_same_plan_json_across_processes(spot: PlanReport, tmp_path: Path) -> None:
    out = tmp_path / "again"
    env = {**os.environ, "PYTHONHASHSEED": "4242"}
    proc = subprocess.run([sys.executable, "-m", "tasp_cli.cli", "plan",
                           str(PROBLEMS / "spot_erase_board.yaml"), "-o", str(out)],
                          env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == str(out)
    assert (out / "plan.json").read_bytes() == (spot.bundle / "plan.json").read_bytes()


def test_unreachable_goal_object_exits_4_naming_the_skill(tmp_path: Path) -> None:
    """The board hung 2.4 m up the wall: out of the arm's reach from every base pose."""
    text = (PROBLEMS / "spot_erase_board.yaml").read_text()
    text = text.replace("pose: {xyz: [0.8, -1.38, 1.0], rpy: [0.0, 0.0, 1.5708]}",
                        "pose: {xyz: [0.8, -1.38, 2.4], rpy: [0.0, 0.0, 1.5708]}")
    text = text.replace("../manifests/", f"{PROBLEMS.parent}/manifests/")
    text = text.replace("../robots/", f"{PROBLEMS.parent}/robots/")
    high = tmp_path / "high.yaml"
    high.write_text(text)
    with pytest.raises(RefinementError) as exc:
        plan(high, tmp_path / "out", max_task_plans=2)
    msg = str(exc.value)
    assert "Erase(b1, e1" in msg
    assert "no IK solution" in msg
    assert not (tmp_path / "out").exists()


def test_second_grasp_head_avoids_the_holding_arm(bimanual: PlanReport) -> None:
    """The holding arm is a real obstacle for the free arm: some straight joint-space
    paths from the free arm's start to a collision-free knife grasp pass through it, and
    the planned head (whichever grasp it chose) is collision-free in a fresh world."""
    import numpy as np

    from tasp_cli.bundle.reader import read_bundle
    from tasp_cli.manifest.load import load_problem
    from tasp_cli.motion import envelope as env
    from tasp_cli.refine.verify import _check_segment
    from tasp_cli.world.kinematics import ik
    from tasp_cli.world.scene import World

    b = read_bundle(bimanual.bundle)
    grasp2 = b.plan.steps[2]
    assert grasp2.skill == "Grasp" and grasp2.args[0] == "k0"
    holder, free = b.plan.steps[0].args[1], grasp2.args[1]
    lp = load_problem(PROBLEMS / "bimanual_peanut_butter.yaml")
    with World.from_problem(lp) as w:
        for st in b.plan.steps[:2]:
            for k, seg in enumerate(st.segments):
                w.set_positions(list(seg.joint_names), seg.points[-1].positions)
                for ev in st.events:
                    if ev.after == k:
                        w.apply_event(ev)
        head = grasp2.segments[0]
        joints = list(head.joint_names)
        start = np.asarray(head.points[0].positions)
        w.set_positions(joints, start)
        assert _check_segment(w, head, frozenset({"k0", *w.attached()}), 0.01,
                              frozenset()) is None
        m = lp.manifest.model
        hits = []
        for g in env.grasp_goals(w, m, m.skills["Grasp"].grasps, {"$obj": "k0", "$hand": free}):
            with w.checker.grasping("k0", free):
                r = ik(w, free, g.pos, g.quat, g.tol_xyz, g.tol_rpy, np.random.default_rng(0),
                       max_restarts=20, ignore=frozenset({"k0", "table"}))
            w.set_positions(joints, start)
            if not r.ok:
                continue
            hit = w.checker.first_collision(joints, start, r.q, step=0.01)
            w.set_positions(joints, start)
            if hit is not None:
                hits += [c for c in hit[1] if c.link_a.startswith(holder)
                         or c.link_b.startswith(holder)]
        assert hits, "no straight path to a knife grasp passes through the holding arm"


def test_goal_configuration_ends_the_plan_with_the_arm_home(tmp_path: Path) -> None:
    text = (PROBLEMS / "bimanual_peanut_butter.yaml").read_text()
    text = text.replace("../manifests/", f"{PROBLEMS.parent}/manifests/")
    home = tmp_path / "home.yaml"
    home.write_text(text + "goal_configuration: {left: home}\n")
    r = plan(home, tmp_path / "out")
    last = json.loads((r.bundle / "plan.json").read_text())["steps"][-1]
    final = last["segments"][-1]
    assert final["kind"] == "tail"
    assert final["points"][-1]["positions"] == pytest.approx([0.0, 0.6, 0.0, -1.4, 0.0, 0.9,
                                                              0.0], abs=1e-6)
