"""Back-jumps refine again every step after the one re-sampled (issue 11, item 1).

mixed_crate: the tin's placement (step 6) finds no room left in the crate because of
where the spice jar (step 4) was put; the back-jump to step 4 must bring step 5 (the
tin picked) back with the new world, not from the cache made before step 4 changed.
crate_loading (two tins of one size) packs on the placement lattice without a
back-jump. Real Fast Downward, OMPL and PyBullet.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from refine_helpers import PROBLEMS, plan

from tasp_cli.manifest.load import load_problem
from tasp_cli.refine.atam import Refiner
from tasp_cli.refine.result import StepRefinement
from tasp_cli.refine.settings import RefineSettings
from tasp_cli.symbolic.task import TaskProblem
from tasp_cli.world.scene import World

CRATE = PROBLEMS / "crate_loading.yaml"
MIXED = PROBLEMS / "mixed_crate.yaml"


def test_backjump_over_two_steps_refines_the_one_between_again(tmp_path: Path) -> None:
    report = plan(MIXED, tmp_path / "crate", seed=1)
    st = report.summary["statistics"]
    assert [str(s["skill"]) for s in report.summary["plan"]] == [
        "Pick", "Place", "Pick", "Place", "Pick", "Place"]
    assert st["task_plans"] == 1
    assert st["backjump_log"] == [{"from": 6, "to": 4, "round": 0,
                                   "reason": "no free placement left on 'crate'",
                                   "because": "which changed what is in the way"}]
    # step 5 started from another world after step 4 was re-sampled
    assert st["re_refinements"] == 1


def test_refinements_after_a_backjump_start_from_the_new_world() -> None:
    """Each step's start state is the end state of the step before it, after the jump
    (the bug: steps between came back from the cache with the world before it)."""
    lp = load_problem(MIXED)
    tp = TaskProblem.from_loaded(lp, initial_poses=True)
    task_plan = tp.solve().plan
    with World.from_problem(lp) as world:
        ref = Refiner(lp, world, RefineSettings(seed=1))
        refs, _, failure = ref.refine_plan(task_plan, 0)
        assert failure is None and refs is not None
        assert [(b.from_step, b.to_step) for b in ref.trace.backjumps] == [(5, 3)]
        assert ref.trace.re_refined == [4]
        starts = ref.trace.starts
        placed = {o.name: o.pos for o in starts[4].objects}["spice"]
        for k in (4, 5):
            now = {o.name: o.pos for o in starts[k].objects}["spice"]
            assert now == placed, k
    assert all(isinstance(r, StepRefinement) for r in refs)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 2, 3, 4, 5])
def test_crate_loading_solves_in_one_task_plan(tmp_path: Path, seed: int) -> None:
    st = plan(CRATE, tmp_path / f"crate{seed}", seed=seed).summary["statistics"]
    assert st["task_plans"] == 1
    assert st["backjumps"] == 0       # two tins of one size: the lattice packs them


@pytest.mark.slow
def test_an_arm_in_the_way_of_every_sample_jumps_back_after_one_ik_query(tmp_path: Path
                                                                         ) -> None:
    """bimanual, seed 4: the right arm's first grasp of the jar leaves it where the left
    arm cannot reach the lid. Every Open sample has the same lid target, so its IK is
    asked once (not once a sample), and no second round of samples is drawn: the
    back-jump to the grasp comes at once, and the plan is the one found before."""
    report = plan(PROBLEMS / "bimanual_peanut_butter.yaml", tmp_path / "bi", seed=4)
    st = report.summary["statistics"]
    first = st["backjump_log"][0]
    assert (first["from"], first["to"]) == (2, 1)
    assert first["reason"] == ("no IK solution at the initiation target (collision): "
                               "the left arm collides with the right arm")
    assert len(report.summary["plan"]) == 5
