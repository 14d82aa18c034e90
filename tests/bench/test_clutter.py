"""The clutter family (benchmarks/gen/clutter.py) and the movable obstructers it needs:
every size is valid and written byte-identically twice; blame finds each block in the
row that blocks the target on its own; K = 1 plans end to end, learning "while c1 is at
c1_pose0, Pick(t, shelf) is blocked" and clearing c1 before the target is picked."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest
from bench_helpers import family, load, plan, written

from tasp_cli.refine.atam import Refiner
from tasp_cli.refine.result import StepFailure
from tasp_cli.refine.settings import RefineSettings
from tasp_cli.symbolic.task import TaskProblem
from tasp_cli.world.scene import World

CLUTTER = family("clutter")


def test_interface() -> None:
    assert CLUTTER.NAME == "clutter" and CLUTTER.SIZE_OFFSET == 1
    assert tuple(range(0, 11)) == CLUTTER.SIZES
    assert set(CLUTTER.QUICK_SIZES) <= set(CLUTTER.SIZES)


def test_every_size_is_valid_and_deterministic(tmp_path: Path) -> None:
    for k in CLUTTER.SIZES:
        first = written("clutter", k, tmp_path / f"a{k}")
        assert set(first) == {f"clutter_{k}.yaml", "clutter_spot.yaml"}
        assert first == written("clutter", k, tmp_path / f"b{k}"), k
        lp = load("clutter", k, tmp_path / f"c{k}")
        blocks = sorted(o for o, s in lp.model.objects.items() if s.movable and o != "t")
        assert blocks == sorted(f"c{j}" for j in range(1, k + 1)), k
        tp = TaskProblem.from_loaded(lp, initial_poses=True)
        on = {a for a in tp.task.init if a[0] == "on"}
        assert on == {("on", o, "shelf") for o in ["t", *blocks]}, k


def test_blame_finds_each_block_that_blocks_alone(tmp_path: Path) -> None:
    lp = load("clutter", 2, tmp_path)
    tp = TaskProblem.from_loaded(lp, initial_poses=True)
    [pick] = tp.solve().plan
    assert str(pick) == "Pick(t, shelf)"
    with World.from_problem(lp) as world:
        ref = Refiner(lp, world, RefineSettings())
        refs, i, failure = ref.refine_plan([pick], 0)
        assert refs is None and isinstance(failure, StepFailure) and i == 0
        step, found, fixed = ref.blame([pick], 0, failure, 0)
    assert step == 0 and "cubby_top" in fixed
    assert sorted(o.obstructer for o in found) == ["c1", "c2"]
    for o in found:
        assert o.kind == "pose" and o.freed_by == "removal"
        assert o.evidence["test"] == "alone" and o.evidence["with_out"] == (
            ["c2"] if o.obstructer == "c1" else ["c1"])


def test_one_block_is_moved_before_the_target_is_picked(tmp_path: Path) -> None:
    out = plan(load("clutter", 1, tmp_path))
    assert out.status == "solved"
    assert [str(s) for s in out.plan] == ["Pick(c1, shelf)", "Place(c1, side)",
                                          "Pick(t, shelf)"]
    [fact] = out.facts
    assert (fact.obstructer, fact.state, fact.kind, fact.skill, fact.args) == (
        "c1", "c1_pose0", "pose", "Pick", ("t", "shelf"))
    prov = fact.provenance
    assert prov["plan"] == ["Pick(t, shelf)"] and prov["step"] == 0
    assert prov["freed_by"] == "removal" and prov["test"] == "removal"
    assert "c1" in prov["contacts"] and prov["context"] == "root"
    assert abs(prov["pose"][0][0] - (CLUTTER.XT - CLUTTER.PITCH)) < 1e-9
    assert out.stats["task_plans"] == 2 and out.stats["facts"] == 1
    # the obstructer really moved: the refined Place put c1 on the side table
    place = out.refinements[1]
    [detach] = [e for e in place.events if e.kind == "detach"]
    assert detach.object == "c1" and detach.pose is not None and detach.pose[0][1] > 0.2


def test_ik_gives_up_when_only_the_hand_is_blocked(tmp_path: Path) -> None:
    """The target's top grasp puts the fingers into the cubby's ceiling: every converged
    solution collides through the hand alone, so IK stops after HAND_BLOCKED of them
    instead of spending all its restarts; the front grasp is solved as before."""
    import numpy as np

    from tasp_cli.motion import envelope as env
    from tasp_cli.world.kinematics import HAND_BLOCKED, IKStatus, ik

    lp = load("clutter", 0, tmp_path)
    skill = lp.manifest.model.skills["Pick"]
    with World.from_problem(lp) as world:
        top, front = env.grasp_goals(world, lp.manifest.model, skill.grasps,
                                     env.bind(skill, ["t", "shelf"]))
        named = frozenset({"t", "shelf"})
        blocked = ik(world, top.group, top.pos, top.quat, top.tol_xyz, top.tol_rpy,
                     np.random.default_rng(0), max_restarts=30, ignore=named)
        hand = set(world.hand_links(top.group))
        free = ik(world, front.group, front.pos, front.quat, front.tol_xyz, front.tol_rpy,
                  np.random.default_rng(0), max_restarts=30, ignore=named)
    assert blocked.status is IKStatus.COLLISION and blocked.attempts <= 30
    assert {c.body_b for c in blocked.contacts} == {"cubby_top"}
    assert all(c.link_a in hand for c in blocked.contacts)
    hits = blocked.attempts
    assert hits >= HAND_BLOCKED and hits < 30
    assert free.ok


def test_rows_up_to_ten_blocks_fit_the_reach(tmp_path: Path) -> None:
    """Beyond 8 blocks the row's blocks get thinner (1 cm gaps kept), so the nearest
    stays where a top grasp clears the robot's body; 11 do not fit and are refused."""
    for k in (8, 9, 10):
        lp = load("clutter", k, tmp_path / f"k{k}")
        xs = sorted(lp.model.objects[f"c{j}"].pose.xyz[0] for j in range(1, k + 1))
        assert xs[0] >= CLUTTER.NEAREST - 1e-9, k
        assert lp.model.objects["t"].pose.xyz[0] == CLUTTER.XT
        gaps = [b - a for a, b in itertools.pairwise(xs)]
        assert all(abs(g - CLUTTER.pitch(k)) < 1e-6 for g in gaps), k
    with pytest.raises(ValueError, match="at most 10 blocks"):
        CLUTTER.text(11)


@pytest.mark.slow
def test_blame_widens_to_blocks_the_failed_queries_never_touched(tmp_path: Path) -> None:
    """K = 7: the failed IK touches c1-c4 and the boxes round its targets meet c5-c6;
    with those out c7 still blocks the arm's way down, so blame widens to the movables
    the step could still meet (nearest first) and finds every block."""
    lp = load("clutter", 7, tmp_path)
    tp = TaskProblem.from_loaded(lp, initial_poses=True)
    [pick] = tp.solve().plan
    with World.from_problem(lp) as world:
        ref = Refiner(lp, world, RefineSettings())
        refs, _i, failure = ref.refine_plan([pick], 0)
        assert refs is None and isinstance(failure, StepFailure)
        assert "c7" not in failure.colliders
        _step, found, _ = ref.blame([pick], 0, failure, 0)
    assert sorted(o.obstructer for o in found) == [f"c{j}" for j in range(1, 8)]
    assert all("c7" in o.evidence["widened"] for o in found)


@pytest.mark.slow
def test_ten_blocks_plan(tmp_path: Path) -> None:
    out = plan(load("clutter", 10, tmp_path))
    assert out.status == "solved" and out.stats["task_plans"] == 2
    assert str(out.plan[-1]) == "Pick(t, shelf)"
    moved = {str(s.args[0]) for s in out.plan if s.skill == "Place"}
    assert moved == {f.obstructer for f in out.facts}
