"""The planning world and the physics world share one robot core (world/core.py).

Why a test: the two worlds answer the same questions about the robot (group joints,
tips, link frames, first joints); written once, they must agree, with the same error
texts, on a mobile and on a fixed robot.
"""

from __future__ import annotations

import numpy as np
import pytest

from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.world.core import RobotCore
from tasp_cli.world.physics import PhysicsWorld
from tasp_cli.world.scene import World


@pytest.mark.parametrize("which", ["spot_lp", "bimanual_lp"])
def test_both_worlds_answer_robot_questions_alike(which: str,
                                                  request: pytest.FixtureRequest) -> None:
    lp: LoadedProblem = request.getfixturevalue(which)
    with World.from_problem(lp) as plan, PhysicsWorld(lp) as sim:
        assert isinstance(plan, RobotCore) and isinstance(sim, RobotCore)
        assert plan.groups() == sim.groups()
        for group in plan.groups():
            joints = plan.group_joints(group)
            assert joints == sim.group_joints(group)
            np.testing.assert_allclose(plan.get_positions(joints), sim.get_positions(joints))
            if group == "base":
                continue
            tip = plan.tip_link(group)
            assert tip == sim.tip_link(group)
            for a, b in zip(plan.link_pose(tip), sim.link_pose(tip), strict=True):
                np.testing.assert_allclose(a, b, atol=1e-9)
            np.testing.assert_allclose(plan.first_joint_position(group),
                                       sim.first_joint_position(group), atol=1e-9)
            assert plan.hand_link_indices(group) == sim.hand_link_indices(group)
        with pytest.raises(KeyError, match="has no joint"):
            plan.joint_indices(["no_such_joint"])
        with pytest.raises(KeyError, match="has no joint"):
            sim.joint_indices(["no_such_joint"])


def test_first_joint_position_is_where_the_joint_sits(spot_lp: LoadedProblem) -> None:
    """The first arm joint's position follows the base: move the base, it moves with it."""
    with World.from_problem(spot_lp) as w:
        arm = next(g for g in w.groups() if g != "base")
        before = w.first_joint_position(arm)
        base = w.group_joints("base")
        q = w.get_positions(base)
        w.set_positions(base, q + np.array([0.5, -0.25, 0.0]))
        np.testing.assert_allclose(w.first_joint_position(arm) - before, [0.5, -0.25, 0.0],
                                   atol=1e-9)


def test_touching_names_what_an_object_rests_on_and_nothing_once_apart(
        spot_lp: LoadedProblem) -> None:
    with World.from_problem(spot_lp) as w:
        movable = [n for n in w.object_names() if w.is_movable(n) and n not in w.attached()]
        resting = {n: w.touching(n) for n in movable}
        assert any(resting.values())          # something stands on something
        for n, near in resting.items():
            assert n not in near and set(near) <= set(w.object_names())
        n = next(k for k, v in resting.items() if v)
        w.set_object_pose(n, [50.0, 50.0, 50.0], [0.0, 0.0, 0.0, 1.0])
        assert w.touching(n) == []


def test_scene_events_apply_to_the_planning_world(spot_lp: LoadedProblem) -> None:
    from types import SimpleNamespace

    def event(kind: str, obj: str, **kw: object) -> SimpleNamespace:
        return SimpleNamespace(**{"kind": kind, "object": obj, "group": None, "state": None,
                                  "pose_xyz": None, "pose_quat": None, **kw})

    with World.from_problem(spot_lp) as w:
        art = next(n for n in w.object_names() if w.model_of(n) is not None)
        other = next(m for m in w.models(art) if m != w.model_of(art))
        w.apply_event(event("model", art, state=other))
        assert w.model_of(art) == other
        obj = next(n for n in w.object_names() if w.is_movable(n) and n not in w.attached())
        arm = next(g for g in w.groups() if g != "base")
        w.apply_event(event("attach", obj, group=arm))
        w.apply_event(event("attach", obj, group=arm))     # already held: no-op
        assert w.attached()[obj] == arm
        w.apply_event(event("detach", obj, pose_xyz=(3.0, 3.0, 0.5),
                            pose_quat=(0.0, 0.0, 0.0, 1.0)))
        assert obj not in w.attached()
        np.testing.assert_allclose(w.object_pose(obj)[0], [3.0, 3.0, 0.5])
