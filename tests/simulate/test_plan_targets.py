"""plan.json's relative target form is the one execution re-resolves: composed with its
reference's pose (the object, or its named frame, where the plan has it when the step
starts) it gives the stored world target, for every kind of target (symmetric grasp
alternatives, placements on a surface, envelope tip targets); a termination relative
to the initiation composes with the step's initiation target."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tasp_cli.bundle.reader import read_bundle
from tasp_cli.simulate.replay import PlanReplay, reference
from tasp_cli.simulate.run import load_inputs
from tasp_cli.world.transforms import angle_between, as_pose, compose, pose_from


@pytest.mark.parametrize("which", ["spot_bundle", "bimanual_bundle"])
def test_relative_targets_compose_to_the_world_targets(which: str,
                                                       request: pytest.FixtureRequest) -> None:
    bundle: Path = request.getfixturevalue(which)
    b = read_bundle(bundle)
    replay = PlanReplay(load_inputs(b))
    kinds = set()
    try:
        for step in b.plan.steps:
            init = None
            for t in step.targets:
                world = as_pose(t.world_xyz, t.world_quat)
                if t.relative_to == "initiation":
                    assert init is not None
                    ref = init
                else:
                    ref = reference(replay.world, t.relative_to, t.frame)
                got = compose(ref, pose_from(t.xyz, t.rpy))
                # a termination is relative to where the tool actually started: inside
                # the initiation target's tolerance
                slack = 1e-4 + (step.targets[0].tol_xyz if t.relative_to == "initiation"
                                else 0.0)
                assert np.linalg.norm(got[0] - world[0]) <= slack, (step.skill, t.relative_to)
                # the replay attaches a grasped object where it stands, refinement at the
                # nominal grasp: they differ by the grasp's IK error (< 1e-3 here)
                turn = 1e-3 + (step.targets[0].tol_rpy if t.relative_to == "initiation" else 0.0)
                assert angle_between(got[1], world[1]) < turn, (step.skill, t.relative_to)
                kinds.add(step.skill)
                init = world if init is None else init
            replay.advance(step)
    finally:
        replay.close()
    assert len(kinds) >= 3
