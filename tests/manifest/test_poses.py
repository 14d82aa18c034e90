"""The one pose resolver (manifest/poses.py): its rules on a constructed chain, and its
two arithmetics (plain Python for the task level, numpy for the planning world) placing
the shipped problems' objects alike; the planning world puts every object where the
resolver says, to the bit."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tasp_cli.manifest.load import load_problem
from tasp_cli.manifest.poses import (
    PlainAlgebra,
    Resolver,
    frames_of,
    shapes_of,
    world_poses,
)
from tasp_cli.manifest.problem import WorldObject
from tasp_cli.world.transforms import ARRAYS, quat_to_matrix

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ["spot_erase_board.yaml", "bimanual_peanut_butter.yaml", "bench/kuka_cook.yaml"]


def _objects() -> dict[str, WorldObject]:
    box = {"box": [0.2, 0.2, 0.2]}
    raw = {
        "cabinet": {"pose": {"xyz": [1.0, 0.0, 0.0], "rpy": [0.0, 0.0, math.pi / 2]},
                    "state": "open", "frames": {"top": {"xyz": [0.0, 0.0, 0.5]}},
                    "models": {"closed": {"shapes": [box]},
                               "open": {"shapes": [box, box],
                                        "frames": {"top": {"xyz": [0.3, 0.0, 0.5]}}}}},
        "tray": {"pose": {"relative_to": "cabinet", "frame": "top", "xyz": [0.1, 0.0, 0.0]},
                 "shape": box},
        "cup": {"pose": {"relative_to": "tray", "xyz": [0.0, 0.0, 0.05],
                         "quat": [0.0, 0.0, math.sin(0.25), math.cos(0.25)]},
                "shape": box},
        "ghost": {"pose": {"relative_to": "cabinet", "frame": "nowhere"}, "shape": box},
    }
    return {k: WorldObject.model_validate(v) for k, v in raw.items()}


def test_a_chain_goes_through_the_parents_current_frame() -> None:
    objs = _objects()
    assert frames_of(objs["cabinet"])["top"].xyz == (0.3, 0.0, 0.5)      # state 'open'
    assert frames_of(objs["cabinet"], "closed")["top"].xyz == (0.0, 0.0, 0.5)
    assert len(shapes_of(objs["cabinet"])) == 2 and len(shapes_of(objs["cabinet"], "closed")) == 1
    poses = world_poses(objs)
    # the cabinet turned a quarter: its frame 'top' (0.3 along its x) lies along world y,
    # and the tray 0.1 further along it
    np.testing.assert_allclose(poses["tray"].pos, (1.0, 0.4, 0.5), atol=1e-12)
    np.testing.assert_allclose(poses["cup"].pos, (1.0, 0.4, 0.55), atol=1e-12)
    yaw = math.atan2(poses["cup"].rot[1][0], poses["cup"].rot[0][0])
    assert yaw == pytest.approx(math.pi / 2 + 0.5)
    # a frame the parent does not have adds nothing (validate reports it)
    np.testing.assert_allclose(poses["ghost"].pos, poses["cabinet"].pos)


def _agree(plain: dict, arrays: dict) -> None:
    assert list(plain) == list(arrays)
    for name, pose in plain.items():
        pos, quat = arrays[name]
        np.testing.assert_allclose(pose.pos, pos, atol=1e-9, err_msg=name)
        np.testing.assert_allclose(np.array(pose.rot), quat_to_matrix(quat), atol=1e-9,
                                   err_msg=name)


def test_both_arithmetics_place_objects_alike() -> None:
    objs = _objects()
    _agree(Resolver(objs, PlainAlgebra()).all(), Resolver(objs, ARRAYS).all())
    for rel in PROBLEMS:
        objects = load_problem(ROOT / "problems" / rel).model.objects
        _agree(world_poses(objects), Resolver(objects, ARRAYS).all())


def test_the_planning_world_places_objects_where_the_resolver_says() -> None:
    from tasp_cli.world.scene import World

    lp = load_problem(ROOT / "problems" / PROBLEMS[0])
    want = Resolver(lp.model.objects, ARRAYS).all()
    assert any(o.pose.relative_to != "world" for o in lp.model.objects.values())
    with World.from_problem(lp) as w:
        for name, (pos, quat) in want.items():
            got = w.object_pose(name)
            assert got[0].tolist() == pos.tolist() and got[1].tolist() == quat.tolist(), name
