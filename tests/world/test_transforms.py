"""Pose math agrees with PyBullet's own conversions and with itself."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tasp_cli.world._pb import p
from tasp_cli.world.transforms import (
    angle_between,
    compose,
    invert,
    planar,
    quat_to_matrix,
    quat_to_rpy,
    relative,
    rotation_vector,
    rpy_to_quat,
    wrap_angle,
)

RNG = np.random.default_rng(11)
RPYS = RNG.uniform([-math.pi, -1.5, -math.pi], [math.pi, 1.5, math.pi], size=(50, 3))


def _same_rotation(a: np.ndarray, b: np.ndarray) -> bool:
    return abs(abs(float(np.dot(a, b))) - 1.0) < 1e-6


@pytest.mark.parametrize("rpy", RPYS[:20].tolist())
def test_rpy_quat_match_pybullet(rpy: list[float]) -> None:
    q = rpy_to_quat(rpy)
    assert _same_rotation(q, np.array(p.getQuaternionFromEuler(rpy)))
    assert quat_to_matrix(q) == pytest.approx(
        np.array(p.getMatrixFromQuaternion(q.tolist())).reshape(3, 3), abs=1e-6)
    assert quat_to_rpy(q) == pytest.approx(rpy, abs=1e-9)


def test_compose_invert_relative_match_pybullet() -> None:
    for rpy_a, rpy_b in zip(RPYS[:25], RPYS[25:], strict=True):
        a = (RNG.normal(size=3), rpy_to_quat(rpy_a))
        b = (RNG.normal(size=3), rpy_to_quat(rpy_b))
        pos, orn = p.multiplyTransforms(a[0].tolist(), a[1].tolist(), b[0].tolist(),
                                        b[1].tolist())
        c = compose(a, b)
        assert c[0] == pytest.approx(pos, abs=1e-6)  # pybullet computes in float32
        assert _same_rotation(c[1], np.array(orn))
        ident = compose(a, invert(a))
        assert ident[0] == pytest.approx(0.0, abs=1e-12)
        assert angle_between(ident[1], [0, 0, 0, 1]) < 1e-7
        back = relative(a, c)
        assert back[0] == pytest.approx(b[0], abs=1e-12)
        assert angle_between(back[1], b[1]) < 1e-7


def test_rotation_vector_and_angles() -> None:
    q = rpy_to_quat([0.0, 0.0, 2.5])
    assert rotation_vector(q) == pytest.approx([0, 0, 2.5])
    assert rotation_vector(-q) == pytest.approx([0, 0, 2.5])  # same rotation, short way
    assert angle_between(q, rpy_to_quat([0, 0, -2.5])) == pytest.approx(2 * math.pi - 5.0)
    assert wrap_angle([math.pi, -math.pi, 3 * math.pi / 2]) == pytest.approx(
        [-math.pi, -math.pi, -math.pi / 2])
    x, y, yaw = planar((np.array([1.0, 2.0, 3.0]), rpy_to_quat([0.0, 0.0, 1.2])))
    assert (x, y, yaw) == pytest.approx((1.0, 2.0, 1.2))
