"""Framing cameras (world/camera.py, issue 14): wherever the robot stands, even pressed
into a corner of the Spot rooms, the keyframe camera is outside every wall, sees the
robot's centre along a clear line, and the robot covers a visible share of the picture
(its pixels in PyBullet's segmentation mask)."""

from __future__ import annotations

import numpy as np
import pytest

from tasp_cli.world.camera import frame_work, render_view
from tasp_cli.world.scene import World

#: Base poses (x, y, yaw) next to walls and in corners of both rooms.
TIGHT = [(-3.55, 2.55, 0.0), (-3.55, -0.95, 3.1), (3.55, 2.55, 1.57), (3.55, -0.95, -1.57),
         (-0.45, 1.75, 0.0), (0.45, 1.75, 3.14), (-1.5, 2.6, 1.57)]


@pytest.mark.parametrize("pose", TIGHT)
def test_the_camera_is_never_inside_a_wall_and_sees_the_robot(spot: World,
                                                              pose: tuple[float, ...]) -> None:
    from tasp_cli.world._pb import p

    spot.set_positions(spot.group_joints("base"), pose)
    w, h = 320, 240
    view = frame_work(spot.client, spot.robot, spot.aabb(spot.robot_name), [], [], set(),
                      aspect=w / h)
    eye = np.array(view.eye)
    for name in spot.object_names():
        lo, hi = spot.aabb(name)
        assert not (np.all(eye > lo) and np.all(eye < hi)), f"camera inside {name}"
    hit = p.rayTestBatch([list(view.eye)], [list(view.target)],
                         physicsClientId=spot.client)[0]
    assert hit[0] in (-1, spot.robot)
    _, seg = render_view(spot.client, view, w, h)
    assert np.count_nonzero(seg == spot.robot) / seg.size > 0.03
