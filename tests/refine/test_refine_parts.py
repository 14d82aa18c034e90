"""Refine's parts on their own: seeding, the back-jump choice, blame, nominal targets,
placement samples. The end-to-end scenarios (test_scenarios.py, test_backjump.py) show
the parts work together; these pin down what each decides, on the real world (PyBullet
DIRECT) where a part reads it.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from worlds import open_world

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.motion import envelope as env
from tasp_cli.motion.seeding import derive_seed, stream, sub_seed
from tasp_cli.refine.atam import Refiner
from tasp_cli.refine.blame import candidates, find_obstructions
from tasp_cli.refine.nominal import at_limit, target_out
from tasp_cli.refine.result import Sampled, StepFailure, StepRefinement, TargetOut
from tasp_cli.refine.samples import near_placement
from tasp_cli.world.transforms import angle_between, compose, pose_from


@pytest.fixture()
def world(spot_lp: LoadedProblem) -> Iterator[Any]:
    yield from open_world(spot_lp)


# ---------------------------------------------------------------------- seeding
def test_streams_are_keyed_by_what_is_drawn() -> None:
    a = stream(0, "plan", 1, "init").random(5)
    assert np.array_equal(a, stream(0, "plan", 1, "init").random(5))
    assert not np.array_equal(a, stream(0, "plan", 2, "init").random(5))
    assert not np.array_equal(a, stream(1, "plan", 1, "init").random(5))
    # keys count by their text: the step index 1 and "1" are the same key
    assert np.array_equal(stream(0, 1).random(3), stream(0, "1").random(3))


def test_integer_seeds_are_never_zero_and_fit_ompl() -> None:
    for k in range(200):
        for s in (sub_seed(0, "nav", k), derive_seed(0, "nav", k)):
            assert 1 <= s < 2**31
    assert sub_seed(3, "head") == sub_seed(3, "head") != sub_seed(4, "head")
    assert derive_seed(3, "head") == derive_seed(3, "head") != derive_seed(4, "head")


# ---------------------------------------------------------------------- back-jumps
def _target(group: str | None) -> TargetOut:
    return TargetOut("tip", group, "world", None, None, (0.0,) * 3, (0.0,) * 3, 0.0, 0.0,
                     (0.0,) * 3, (0.0, 0.0, 0.0, 1.0))


def test_backjump_goes_to_the_latest_step_that_changed_what_is_in_the_way() -> None:
    refs: list[StepRefinement | None] = [
        StepRefinement(changed=("a",)), None, StepRefinement(changed=("b", "a")),
        StepRefinement(targets=[_target("left")]), StepRefinement()]
    plan = list(range(len(refs)))
    jump = Refiner._backjump
    assert jump(plan, refs, 4, StepFailure("x", colliders=("a",))) == 2
    assert jump(plan, refs, 2, StepFailure("x", colliders=("a",))) == 0
    assert jump(plan, refs, 4, StepFailure("x", colliders=("c",))) is None
    # another arm in the way: the step that last moved that group
    assert jump(plan, refs, 4, StepFailure("x", groups=("left",))) == 3
    assert jump(plan, refs, 4, StepFailure("x", groups=("right",))) is None


# ---------------------------------------------------------------------- blame
def test_blame_candidates_are_the_movable_colliders_in_their_order(world: Any) -> None:
    pool = [n for n in world.movable_or_articulated() if n not in world.attached()]
    fixed = [n for n in world.object_names() if n not in world.movable_or_articulated()]
    assert len(pool) >= 3 and fixed
    first, second, excluded = pool[0], pool[1], pool[2]
    failure = StepFailure("x", colliders=(fixed[0], second, excluded, first))
    assert candidates(world, failure, [excluded]) == [second, first]


def test_find_obstructions_names_the_model_that_frees_the_step(world: Any) -> None:
    art = next(n for n in world.movable_or_articulated() if world.model_of(n) is not None)
    before = world.model_of(art)
    other = next(m for m in world.models(art) if m != before)
    snap = world.snapshot()
    found, fixed = find_obstructions(world, StepFailure("blocked", colliders=(art,)), [],
                                     lambda: world.model_of(art) == other)
    assert [(o.obstructer, o.state, o.kind, o.freed_by) for o in found] == \
        [(art, before, "model", other)]
    assert fixed == []
    assert world.model_of(art) == before and world.snapshot() == snap


# ---------------------------------------------------------------------- nominal
def test_at_limit_is_within_the_margin_of_either_limit(world: Any) -> None:
    group = next(g for g in world.groups() if g != "base")
    joints = world.group_joints(group)
    lo, hi = world.joint_limits(joints)
    mid = (lo + hi) / 2
    assert not at_limit(world, joints, mid)
    near_lo = mid.copy()
    near_lo[0] = lo[0] + 0.01
    assert at_limit(world, joints, near_lo)
    near_hi = mid.copy()
    near_hi[-1] = hi[-1] - 0.01
    assert at_limit(world, joints, near_hi)
    assert not at_limit(world, joints, near_hi, margin=0.005)


def test_an_object_relative_target_resolves_back_to_the_world_pose(world: Any) -> None:
    group = next(g for g in world.groups() if g != "base")
    obj = world.object_names()[0]
    pos, quat = compose(world.object_pose(obj), pose_from([0.1, -0.2, 0.3], [0.2, 0.0, 1.0]))
    # the declared xyz/rpy are not the tip relative to the object (as for a grasp): the
    # stored form is computed from the world
    goal = env.TipGoal(group, pos, quat, 0.01, 0.05, None, obj, None, (9.0, 9.0, 9.0),
                       (0.0, 0.0, 0.0))
    t = target_out(goal, world)
    assert t.kind == "tip" and t.relative_to == obj and t.group == group
    back = compose(world.object_pose(obj), pose_from(list(t.xyz), list(t.rpy)))
    np.testing.assert_allclose(back[0], pos, atol=1e-9)
    assert angle_between(back[1], quat) < 1e-9
    np.testing.assert_allclose(t.world_xyz, pos)
    world_goal = env.TipGoal(group, pos, quat, 0.01, 0.05, None, "world", None,
                             tuple(pos.tolist()), (0.0, 0.0, 0.0))
    assert target_out(world_goal).xyz == tuple(pos.tolist())
    with pytest.raises(ValueError, match="needs the world"):
        target_out(goal)


# ---------------------------------------------------------------------- samples
def test_a_placement_near_an_avoided_one_counts_as_the_same_choice() -> None:
    avoid = frozenset({Sampled("placement", (0.5, 0.5, 0.3)), Sampled("grasp", (0.0, 0.0))})
    assert near_placement((0.52, 0.49, 0.9), avoid, 0.05)
    assert not near_placement((0.6, 0.5, 0.3), avoid, 0.05)
    assert not near_placement((0.0, 0.0, 0.0), avoid, 0.05)   # grasps are not placements
