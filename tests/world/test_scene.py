"""The world built from a problem: poses, frames, static models, attachments, snapshots,
independence of worlds, and a quiet, lazy package."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from tasp_cli.manifest.load import LoadedProblem, load_problem
from tasp_cli.world._pb import p
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import angle_between, compose, invert, rpy_to_quat

ROOT = Path(__file__).resolve().parents[2]


def _body_pose(w: World, name: str) -> tuple[np.ndarray, np.ndarray]:
    pos, orn = p.getBasePositionAndOrientation(w.body_of(name), physicsClientId=w.client)
    return np.array(pos), np.array(orn)


def test_objects_and_robot_start(spot: World, spot_lp: LoadedProblem) -> None:
    assert spot.object_names() == list(spot_lp.model.objects)
    assert spot.name_of(spot.robot) == "spot" and spot.body_of("spot") == spot.robot
    assert spot.name_of(spot.body_of("f1")) == "f1"
    start = spot_lp.model.robot
    assert spot.get_positions(spot.group_joints("base")) == pytest.approx(start.base)
    assert spot.get_positions(spot.group_joints("arm")) == pytest.approx(
        spot_lp.manifest.model.robot.configurations[start.configuration]["arm"])
    b1 = spot_lp.model.objects["b1"].pose
    assert spot.object_pose("b1")[0] == pytest.approx(b1.xyz)
    assert angle_between(spot.object_pose("b1")[1], rpy_to_quat(b1.rpy)) < 1e-9
    assert sorted(spot.movable_or_articulated()) == ["c1", "d1", "e1"]
    assert spot.attached() == {}


def test_limits(spot: World, bimanual: World) -> None:
    lo, hi = spot.joint_limits(spot.group_joints("base"))
    assert lo == pytest.approx([-20, -20, -math.pi]) and hi == pytest.approx([20, 20, math.pi])
    lo, hi = spot.joint_limits(["arm_el0"])
    assert (lo[0], hi[0]) == pytest.approx((0.0, 3.14159))
    assert spot.velocity_limits(["arm_sh0", "arm_el1"]) == pytest.approx([2.0, 3.0])
    assert bimanual.groups() == ["left", "right"]
    with pytest.raises(KeyError, match="no joint group 'base'"):
        bimanual.group_joints("base")


def test_pose_relative_to_a_frame_follows_the_model(spot: World,
                                                    spot_lp: LoadedProblem) -> None:
    """e1 lies in c1's drawer frame: opening the drawer carries it out, closing it back."""
    c1 = spot_lp.model.objects["c1"]
    e1 = spot_lp.model.objects["e1"].pose
    assert (e1.relative_to, e1.frame) == ("c1", "drawer")
    drawer = spot.frame_pose("c1", "drawer")
    assert spot.object_pose("e1")[0] == pytest.approx(drawer[0] + e1.xyz)  # c1 not rotated
    closed_pos = spot.object_pose("e1")[0]
    spot.set_model("c1", "open")
    assert spot.model_of("c1") == "open"
    handle = np.add(c1.pose.xyz, c1.models["open"].frames["handle"].xyz)
    assert spot.frame_pose("c1", "handle")[0] == pytest.approx(handle)
    shift = np.subtract(c1.models["open"].frames["drawer"].xyz,
                        c1.models["closed"].frames["drawer"].xyz)
    assert np.linalg.norm(shift) > 0.1
    assert spot.object_pose("e1")[0] == pytest.approx(closed_pos + shift)
    assert _body_pose(spot, "e1")[0] == pytest.approx(closed_pos + shift)
    spot.set_model("c1", "closed")
    assert spot.object_pose("e1")[0] == pytest.approx(closed_pos)
    with pytest.raises(KeyError, match="no static model 'ajar'"):
        spot.set_model("c1", "ajar")
    with pytest.raises(KeyError, match="has no frame 'knob'"):
        spot.frame_pose("c1", "knob")


def test_static_model_switch_changes_geometry(spot: World) -> None:
    """Only the current model collides; the other one is parked and inert. (The door:
    hinge at (0, -0.45); closed slab 0.04 x 0.9 along +y, open slab 0.9 x 0.04 along +x;
    the robot's padding 0.01 grows fixed and articulated objects.)"""
    base = spot.group_joints("base")
    over_open_slab = [1.2, -0.2, 0.0]   # the body's south edge over the open slab's end
    assert spot.checker.is_valid(base, over_open_slab)
    spot.set_model("d1", "open")
    assert not spot.checker.is_valid(base, over_open_slab)
    hit = {c.body_b for c in spot.checker.contacts()}
    assert hit == {"d1"}
    lo, hi = spot.aabb("d1")
    assert lo[:2] == pytest.approx([0.0 - 0.01, -0.47 - 0.01], abs=2e-3)  # padding 0.01
    assert hi[:2] == pytest.approx([0.9 + 0.01, -0.43 + 0.01], abs=2e-3)
    lo_c, hi_c = spot.aabb("d1", "closed")  # the inactive model where it would be
    assert lo_c[:2] == pytest.approx([-0.03, -0.46], abs=1e-9)
    assert hi_c[:2] == pytest.approx([0.03, 0.46], abs=1e-9)
    spot.set_model("d1", "closed")
    assert spot.checker.contacts() == []


def test_attach_carries_and_detach_releases(spot: World) -> None:
    arm = spot.group_joints("arm")
    grasp = (np.array([0.02, 0.0, 0.0]), rpy_to_quat([0.0, -1.5708, 0.0]))
    spot.attach("e1", "arm", grasp)
    assert spot.attached() == {"e1": "arm"}
    for q in ([0.0, -1.14, 2.25, 0.0, -1.11, 0.0], [0.5, -1.0, 1.8, 0.3, 0.2, -0.4]):
        spot.set_positions(arm, q)
        want = compose(spot.link_pose("gripper_tip"), grasp)
        got = _body_pose(spot, "e1")
        assert got[0] == pytest.approx(want[0], abs=1e-6)
        assert angle_between(got[1], want[1]) < 1e-6
    with pytest.raises(ValueError, match="detach it first"):
        spot.set_object_pose("e1", [0, 0, 1], [0, 0, 0, 1])
    spot.detach("e1")
    here = spot.object_pose("e1")
    spot.set_positions(arm, [0.0, -3.1, 3.1, 0.0, 0.0, 0.0])
    assert spot.object_pose("e1")[0] == pytest.approx(here[0])
    assert _body_pose(spot, "e1")[0] == pytest.approx(here[0])
    with pytest.raises(ValueError, match="not movable"):
        spot.attach("f1", "arm")


def test_attach_keeps_relative_pose_by_default(spot: World) -> None:
    before = spot.object_pose("e1")
    rel = compose(invert(spot.link_pose("gripper_tip")), before)
    spot.attach("e1", "arm")
    assert spot.object_pose("e1")[0] == pytest.approx(before[0], abs=1e-6)
    assert spot.grasp_of("e1")[0] == pytest.approx(rel[0])


def _state(w: World) -> tuple:
    """Everything geometric, read back from PyBullet itself."""
    joints = tuple(round(v, 9) for v in w.get_positions(w.movable_joints()))
    bodies = tuple((n, w.model_of(n), *(tuple(np.round(x, 6)) for x in _body_pose(w, n)))
                   for n in w.object_names())
    return joints, bodies, tuple(sorted(w.attached().items()))


def test_snapshot_restore_round_trips_everything(spot: World) -> None:
    s0, st0 = spot.snapshot(), _state(spot)
    base, arm = spot.group_joints("base"), spot.group_joints("arm")
    spot.set_positions(base, [1.5, 0.3, 2.0])
    spot.set_positions(arm, [0.3, -1.2, 2.0, 0.1, -0.5, 0.2])
    spot.set_model("c1", "open")
    spot.set_model("d1", "open")
    spot.attach("e1", "arm", (np.array([0.01, 0, 0]), np.array([0, 0, 0, 1.0])))
    spot.set_object_pose("f1", [2.4, 2.6, 0.0], rpy_to_quat([0, 0, 0.3]))
    s1, st1 = spot.snapshot(), _state(spot)
    assert st1 != st0
    spot.restore(s0)
    assert _state(spot) == st0 and spot.snapshot() == s0
    assert spot.checker.contacts() == []
    in_drawer = spot.object_pose("e1")[0]
    spot.set_model("c1", "open")     # e1 rides along again: its anchor came back
    assert spot.object_pose("e1")[0][0] > in_drawer[0] + 0.1
    spot.restore(s1)
    assert _state(spot) == st1
    spot.set_positions(arm, [0.0, -1.14, 2.25, 0.0, -1.11, 0.0])  # still carried
    want = compose(spot.link_pose("gripper_tip"), spot.grasp_of("e1"))
    assert _body_pose(spot, "e1")[0] == pytest.approx(want[0], abs=1e-6)
    assert s1.as_dict()["attached"][0]["obj"] == "e1"


def test_worlds_are_independent_and_close(spot_lp: LoadedProblem) -> None:
    a, b = World.from_problem(spot_lp), World.from_problem(spot_lp)
    try:
        assert a.client != b.client
        a.set_model("d1", "open")
        a.set_positions(a.group_joints("base"), [0.6, -0.53, -1.5708])
        assert b.model_of("d1") == "closed"
        assert b.get_positions(b.group_joints("base")) == pytest.approx([-1.5, 2.0, 0.0])
        assert b.checker.is_valid(b.group_joints("base"), [0.6, -0.53, -1.5708])
        assert not a.checker.is_valid(a.group_joints("base"), [0.6, -0.53, -1.5708])
    finally:
        a.close()
    assert a.closed and not p.getConnectionInfo(a.client)["isConnected"]
    assert b.checker.is_valid(b.group_joints("base"), [-1.5, 2.0, 0.0])
    with b:
        pass
    assert not p.getConnectionInfo(b.client)["isConnected"]


def test_mesh_objects_and_padding(tmp_path: Path) -> None:
    import trimesh

    trimesh.creation.box(extents=(0.2, 0.4, 0.6)).export(tmp_path / "crate.obj")
    problem = tmp_path / "crate.yaml"
    problem.write_text(textwrap.dedent(f"""\
        tasp: 1
        name: crate
        manifest: {ROOT / "manifests" / "bimanual.yaml"}
        objects:
          crate:
            type: food
            movable: true
            padding: 0.02
            pose: {{xyz: [0.6, 0.0, 0.3]}}
            shape: {{mesh: crate.obj, scale: 0.5}}
        robot: {{configuration: home}}
        goal: [buttered(crate)]
        """))
    with World.from_problem(load_problem(problem)) as w:
        lo, hi = w.aabb("crate")
        assert hi - lo == pytest.approx(np.array([0.1, 0.2, 0.3]) + 0.04, abs=0.01)
        assert w.checker.contacts() == []
        w.set_object_pose("crate", [0.1, 0.15, 1.15], [0, 0, 0, 1])  # on the left arm base
        assert {c.body_b for c in w.checker.contacts()} == {"crate"}


def test_import_is_lazy_and_quiet() -> None:
    code = ("import sys, tasp_cli.world as w; assert 'pybullet' not in sys.modules; "
            "from tasp_cli.manifest.load import load_problem; "
            f"lp = load_problem({str(ROOT / 'problems' / 'spot_erase_board.yaml')!r}); "
            "world = w.World.from_problem(lp); world.close(); print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=60)
    assert out.stdout == "ok\n"
    assert out.stderr == ""


def test_fixed_base_pose_and_objects_held_at_the_start(tmp_path: Path) -> None:
    text = (ROOT / "problems" / "bimanual_peanut_butter.yaml").read_text()
    text = text.replace("manifest: ../manifests/bimanual.yaml",
                        f"manifest: {ROOT / 'manifests' / 'bimanual.yaml'}")
    assert "robot:\n  configuration: home\n" in text
    text = text.replace("robot:\n  configuration: home\n", textwrap.dedent("""\
        robot:
          configuration: home
          pose: {xyz: [-0.05, 0.0, 0.0]}
          holding:
            k0: {group: right, grasp: {xyz: [0.0, 0.0, 0.02], rpy: [3.1416, 0.0, 0.0]}}
        """))
    path = tmp_path / "held.yaml"
    path.write_text(text)
    with World.from_problem(load_problem(path)) as w:
        assert w.link_pose("torso")[0] == pytest.approx([-0.05, 0.0, 0.0])
        assert w.attached() == {"k0": "right"}
        want = compose(w.link_pose("right_tip"), w.grasp_of("k0"))
        assert w.object_pose("k0")[0] == pytest.approx(want[0], abs=1e-6)
        # home points the tips (nearly) straight down: k0 hangs 2 cm below the tip
        assert w.object_pose("k0")[0] == pytest.approx(w.link_pose("right_tip")[0]
                                                      + [0, 0, -0.02], abs=1e-3)
        assert w.checker.contacts() == []
