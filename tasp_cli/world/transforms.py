"""Rigid-pose math in numpy: quaternions (xyzw), URDF rpy, compose and invert.

Why a module of our own: the world layer, the motion layer and tests all turn
manifest poses (``xyz`` + ``rpy`` in URDF's fixed-axis X, Y, Z convention, or a
quaternion) into world poses, and compare orientations with a tolerance. Doing it
here, in numpy only, keeps that arithmetic out of PyBullet (no client needed, so it
works in ``tasp validate`` and in pure unit tests) and in one convention.

A pose is a pair ``(position (3,), quaternion xyzw (4,))`` of float arrays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tasp_cli.manifest.common import Pose as PoseSpec
from tasp_cli.manifest.common import quat_to_rpy as _quat_to_rpy
from tasp_cli.manifest.problem import Frame

Array = NDArray[np.float64]
PoseT = tuple[Array, Array]

IDENTITY_QUAT = np.array([0.0, 0.0, 0.0, 1.0])


def as_pose(pos: ArrayLike, quat: ArrayLike | None = None) -> PoseT:
    """Copy a position and an (optional) quaternion into float arrays, normalised."""
    p = np.array(pos, dtype=float).reshape(3)
    q = IDENTITY_QUAT.copy() if quat is None else normalize(quat)
    return p, q


def normalize(q: ArrayLike) -> Array:
    v = np.array(q, dtype=float).reshape(4)
    n = float(np.linalg.norm(v))
    if n == 0.0 or not math.isfinite(n):
        raise ValueError(f"not a rotation quaternion: {list(v)}")
    return v / n


def rpy_to_quat(rpy: Sequence[float]) -> Array:
    """URDF rpy (roll about X, then pitch about Y, then yaw about Z, fixed axes) -> xyzw."""
    r, p, y = (0.5 * float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), \
        math.cos(y), math.sin(y)
    return np.array([
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ])


def quat_to_rpy(q: ArrayLike) -> Array:
    """xyzw -> URDF rpy; pitch in [-pi/2, pi/2] (the manifest's conversion, on numpy
    input; a zero or non-finite quaternion is an error here)."""
    return np.array(_quat_to_rpy(tuple(float(v) for v in normalize(q))))


def yaw_quat(yaw: float) -> Array:
    return np.array([0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)])


def quat_mul(a: ArrayLike, b: ArrayLike) -> Array:
    """Hamilton product a * b (apply b first, then a)."""
    ax, ay, az, aw = np.asarray(a, dtype=float)
    bx, by, bz, bw = np.asarray(b, dtype=float)
    return np.array([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ])


def quat_conj(q: ArrayLike) -> Array:
    v = np.array(q, dtype=float)
    v[:3] = -v[:3]
    return v


def quat_to_matrix(q: ArrayLike) -> Array:
    return unit_quat_matrix(normalize(q))


def unit_quat_matrix(q: ArrayLike) -> Array:
    """The rotation matrix of a quaternion taken as unit already (PyBullet's, to float
    precision): not normalized again, so that its rounding is the caller's."""
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def rotate(q: ArrayLike, v: ArrayLike) -> Array:
    return quat_to_matrix(q) @ np.asarray(v, dtype=float)


def compose(a: PoseT, b: PoseT) -> PoseT:
    """a * b: the pose b, given in frame a, expressed in a's parent frame."""
    return a[0] + rotate(a[1], b[0]), normalize(quat_mul(a[1], b[1]))


def invert(a: PoseT) -> PoseT:
    qi = quat_conj(normalize(a[1]))
    return -rotate(qi, a[0]), qi


def relative(a: PoseT, b: PoseT) -> PoseT:
    """b expressed in frame a: inv(a) * b."""
    return compose(invert(a), b)


def rotation_vector(q: ArrayLike) -> Array:
    """Axis * angle of a quaternion, angle in [0, pi] (the short way round)."""
    v = normalize(q)
    if v[3] < 0:
        v = -v
    s = float(np.linalg.norm(v[:3]))
    if s < 1e-12:
        return 2.0 * v[:3]
    return (2.0 * math.atan2(s, v[3]) / s) * v[:3]


def angle_between(a: ArrayLike, b: ArrayLike) -> float:
    """Geodesic angle between two orientations, in [0, pi]."""
    d = abs(float(np.dot(normalize(a), normalize(b))))
    return 2.0 * math.acos(min(1.0, d))


def wrap_angle(a: ArrayLike) -> Array:
    """Angles into [-pi, pi)."""
    return (np.asarray(a, dtype=float) + math.pi) % (2.0 * math.pi) - math.pi


def planar(pose: PoseT) -> tuple[float, float, float]:
    """(x, y, yaw) of a pose projected on the floor: the heading of its x axis."""
    r = quat_to_matrix(pose[1])
    return float(pose[0][0]), float(pose[0][1]), math.atan2(r[1, 0], r[0, 0])


def pose_from(xyz: Sequence[float], rpy: Sequence[float] | None = None,
              quat: Sequence[float] | None = None) -> PoseT:
    """A pose from manifest fields: ``xyz`` with ``rpy`` or ``quat`` (identity if neither)."""
    if quat is not None:
        return as_pose(xyz, quat)
    return as_pose(xyz, rpy_to_quat(rpy) if rpy is not None else None)


def slerp(q0: ArrayLike, q1: ArrayLike, t: float) -> Array:
    """Spherical interpolation between two quaternions, the short way round."""
    a, b = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    d = float(np.dot(a, b))
    if d < 0:
        b, d = -b, -d
    if d > 0.9995:
        q = a + t * (b - a)
        return q / np.linalg.norm(q)
    th = math.acos(d)
    return (math.sin((1 - t) * th) * a + math.sin(t * th) * b) / math.sin(th)


class ArrayAlgebra:
    """The manifest's pose resolver (``manifest/poses.py``) in this module's terms, for
    the planning world. An anchored object's own pose is read back as its anchor keeps
    it (renormalized), the way a re-pose after its parent moves reads it, so that the
    first placement and every later one agree to the bit."""

    def local(self, pose: PoseSpec) -> PoseT:
        return pose_from(pose.xyz, pose.rpy, pose.quat)

    def frame(self, base: PoseT, frame: Frame) -> PoseT:
        return compose(base, pose_from(frame.xyz, frame.rpy))

    def anchored(self, base: PoseT, local: tuple[ArrayLike, ArrayLike]) -> PoseT:
        return compose(base, as_pose(*local))


ARRAYS = ArrayAlgebra()
