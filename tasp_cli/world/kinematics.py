"""Kinematics on a World: FK, IK for a tip or a tool frame, base poses in a region.

Why our own damped-least-squares IK instead of ``calculateInverseKinematics``:
PyBullet's solver moves every DoF in the chain (a planar base's virtual joints too,
which must stay put while the arm reaches), treats limits only as a soft null-space
pull, and targets link frames only. Here the solved joints are exactly the group's,
limits are enforced by projection every step, the error is measured at the tool frame
(the eraser's face, the knife's blade) with the Jacobian taken at that point, and an
orientation tolerance of pi drops the rotation rows ("any orientation"). The robust
loop of NOTES-deps is kept: restarts from random seeds drawn from the caller's
Generator, acceptance only within limits, within tolerance and collision-free.

Every function leaves the world as it found it; results carry a status, never None.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.manifest.common import is_param
from tasp_cli.manifest.model import BaseRegion, FaceYaw
from tasp_cli.world._pb import p
from tasp_cli.world.collision import Contact
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import (
    Array,
    PoseT,
    as_pose,
    compose,
    planar,
    quat_to_matrix,
    wrap_angle,
)

Resolver = Callable[[str], str] | Mapping[str, str] | None

#: Converged solutions that collide only through the hand (and what it holds) after
#: which IK gives up. The hand is rigid with the tip and every converged solution puts
#: the tip within a fraction of a millimetre of the same pose, so when the hand itself
#: is in the way (fingers under a shelf's ceiling, against the neighbour of the object
#: to grasp) no other arm configuration frees it: the remaining restarts would be spent
#: on a target that is infeasible as posed (measured: most of a blocked grasp's cost).
HAND_BLOCKED = 3


class IKStatus(StrEnum):
    SOLVED = "solved"
    UNREACHABLE = "unreachable"     # no restart came within tolerance
    COLLISION = "collision"         # within tolerance, but every such solution collided
    BASE_COLLISION = "base_collision"  # (base + arm) every sampled base pose collided


@dataclass(frozen=True)
class IKResult:
    status: IKStatus
    q: Array | None                 # values of ``joints`` when solved
    error_pos: float                # of the best attempt, m
    error_rot: float                # of the best attempt, rad
    attempts: int                   # restarts used
    joints: tuple[str, ...] = ()
    contacts: tuple[Contact, ...] = ()  # of a solution that collided (for blame)

    @property
    def ok(self) -> bool:
        return self.status is IKStatus.SOLVED


@dataclass(frozen=True)
class BaseIKResult:
    status: IKStatus
    base: Array | None              # x, y, yaw
    q: Array | None                 # the group's joints
    attempts: int                   # base poses tried
    ik: IKResult | None = None

    @property
    def ok(self) -> bool:
        return self.status is IKStatus.SOLVED


def fk(world: World, link: str, joints: list[str] | None = None,
       values: ArrayLike | None = None) -> PoseT:
    """A robot link's world pose, at ``values`` of ``joints`` if given (state restored)."""
    if joints is None:
        return world.link_pose(link)
    before = world.get_positions(joints)
    try:
        world.set_positions(joints, values)  # type: ignore[arg-type]
        return world.link_pose(link)
    finally:
        world.set_positions(joints, before)


def tool_offset(world: World, group: str, tool: tuple[str, str] | None) -> PoseT:
    """The tool frame in the tip frame: grasp (object in tip) * frame (in object); an
    empty frame name is the object's own origin."""
    if tool is None:
        return as_pose((0, 0, 0))
    obj, frame = tool
    if world.attached().get(obj) != group:
        raise ValueError(f"tool frame '{frame}' is on '{obj}', which group '{group}' does "
                         "not hold")
    if not frame:
        return world.grasp_of(obj)
    return compose(world.grasp_of(obj), world.frame_local(obj, frame))


def tool_pose(world: World, group: str, tool: tuple[str, str] | None = None) -> PoseT:
    return compose(world.link_pose(world.tip_link(group)), tool_offset(world, group, tool))


class _Solver:
    """One IK problem: DLS iterations from a seed, on the group's joints only.

    The loop runs hundreds of times per plan step, so it stays on plain floats and
    pybullet's own transform math where numpy's per-call overhead would dominate a
    7-vector (measured: about half the time of an iteration)."""

    def __init__(self, world: World, group: str, target: PoseT, tool: PoseT,
                 pos_only: bool) -> None:
        rb = world.rb
        self.w, self.cid, self.robot = world, world.client, world.robot
        self.joints = world.group_joints(group)
        self.idx = world.joint_indices(self.joints)
        self.tip = rb.link(world.tip_link(group))
        self.cols = [rb.movable.index(j) for j in self.idx]
        self.lo, self.hi = world.joint_limits(self.joints)
        self.wrap = (self.hi - self.lo) >= 2 * math.pi - 1e-9
        self.any_wrap = bool(self.wrap.any())
        self.full = world.get_positions(rb.movable_names)
        self.zeros = [0.0] * len(self.full)
        self.target, self.tool, self.pos_only = target, tool, pos_only
        self._tool = (tool[0].tolist(), tool[1].tolist())
        self._tq = target[1].tolist()
        self.eye = 1e-4 * np.eye(3 if pos_only else 6)   # lambda^2 I of the damped solve
        ls = p.getLinkState(self.robot, self.tip, physicsClientId=self.cid)
        # the Jacobian point is given in the link's centre-of-mass frame
        r_in = quat_to_matrix(ls[3])
        self.local = (r_in.T @ (tool[0] - np.array(ls[2]))).tolist()

    def error(self, q: Array) -> tuple[Array, Array]:
        p.resetJointStatesMultiDof(self.robot, self.idx, q.reshape(-1, 1).tolist(),
                                   physicsClientId=self.cid)
        ls = p.getLinkState(self.robot, self.tip, computeForwardKinematics=1,
                            physicsClientId=self.cid)
        pos, quat = p.multiplyTransforms(ls[4], ls[5], self._tool[0], self._tool[1],
                                         physicsClientId=self.cid)
        return self.target[0] - pos, _rotation_error(self._tq, quat)

    def solve(self, q: Array, conv_p: float, conv_r: float, iters: int
              ) -> tuple[Array, float, float]:
        best = (q.copy(), math.inf, math.inf)
        best_score = math.inf
        stall = 0
        for _ in range(iters):
            e_p, e_r = self.error(q)
            ep = math.sqrt(e_p[0] * e_p[0] + e_p[1] * e_p[1] + e_p[2] * e_p[2])
            er = math.sqrt(e_r[0] * e_r[0] + e_r[1] * e_r[1] + e_r[2] * e_r[2])
            score = ep + (0.0 if self.pos_only else 0.3 * er)
            if score < best_score - 1e-7:
                best, best_score, stall = (q.copy(), ep, er), score, 0
            else:
                stall += 1
            if (ep <= conv_p and (self.pos_only or er <= conv_r)) or stall > 12:
                break
            self.full[self.cols] = q
            jl, ja = p.calculateJacobian(self.robot, self.tip, self.local, self.full.tolist(),
                                         self.zeros, self.zeros, physicsClientId=self.cid)
            if self.pos_only:
                jac, err = np.asarray(jl)[:, self.cols], e_p
            else:
                jac = np.asarray((*jl, *(tuple(0.5 * v for v in row) for row in ja)))[:, self.cols]
                err = np.concatenate([e_p, 0.5 * e_r])
            dq = jac.T @ np.linalg.solve(jac @ jac.T + self.eye, err)
            step = float(np.max(np.abs(dq)))
            if step > 0.4:
                dq *= 0.4 / step
            q = q + dq
            q = np.where(self.wrap, wrap_angle(q), np.clip(q, self.lo, self.hi)) \
                if self.any_wrap else np.clip(q, self.lo, self.hi)
        return best


def _rotation_error(target: list[float], quat: tuple[float, ...]) -> Array:
    """The rotation vector of target * conj(quat), the short way round (plain floats:
    the same as ``rotation_vector(quat_mul(target, quat_conj(quat)))``)."""
    ax, ay, az, aw = target
    bx, by, bz, bw = -quat[0], -quat[1], -quat[2], quat[3]
    x = aw * bx + ax * bw + ay * bz - az * by
    y = aw * by - ax * bz + ay * bw + az * bx
    z = aw * bz + ax * by - ay * bx + az * bw
    w = aw * bw - ax * bx - ay * by - az * bz
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if w < 0:
        n = -n
    x, y, z, w = x / n, y / n, z / n, w / n
    s = math.sqrt(x * x + y * y + z * z)
    k = 2.0 if s < 1e-12 else 2.0 * math.atan2(s, w) / s
    return np.array((k * x, k * y, k * z))


def ik(world: World, group: str, target_pos: ArrayLike, target_quat: ArrayLike,
       tol_xyz: float, tol_rpy: float, rng: np.random.Generator, *,
       tool: tuple[str, str] | None = None, max_restarts: int = 20, max_iters: int = 100,
       seed: ArrayLike | None = None, ignore: frozenset[str] = frozenset(),
       check_collisions: bool = True) -> IKResult:
    """Joint values of ``group`` that put its tip (or ``tool`` = (held object, frame))
    at the target within ``tol_xyz`` metres and ``tol_rpy`` radians (geodesic angle;
    pi or more: any orientation), within limits and collision-free (contacts with
    ``ignore`` objects allowed). Restart 0 starts from ``seed`` (default: the current
    values), later ones from uniform draws of ``rng``. Other joints stay fixed."""
    target = as_pose(target_pos, target_quat)
    offset = tool_offset(world, group, tool)
    pos_only = tol_rpy >= math.pi
    sv = _Solver(world, group, target, offset, pos_only)
    start = world.get_positions(sv.joints)
    q0 = start if seed is None else np.asarray(seed, dtype=float)
    conv_p = max(1e-5, min(0.1 * tol_xyz, 1e-3))
    conv_r = max(1e-4, min(0.1 * tol_rpy, 1e-2))
    best_p, best_r, status, contacts = math.inf, math.inf, IKStatus.UNREACHABLE, ()
    rigid = _rigid_with_tip(world, group) if check_collisions else None
    hand_hits = attempt = 0
    try:
        for attempt in range(1, max_restarts + 1):
            seed_q = q0 if attempt == 1 else rng.uniform(sv.lo, sv.hi)
            seed_q = np.where(sv.wrap, wrap_angle(seed_q), np.clip(seed_q, sv.lo, sv.hi))
            q, ep, er = sv.solve(seed_q, conv_p, conv_r, max_iters)
            if ep + er < best_p + best_r:
                best_p, best_r = ep, er
            if ep > tol_xyz or (not pos_only and er > tol_rpy):
                continue
            if check_collisions:
                world.set_positions(sv.joints, q)
                found = world.checker.contacts(ignore)
                if found:
                    status, contacts = IKStatus.COLLISION, tuple(found)
                    if rigid is not None and all(rigid(c) for c in found):
                        hand_hits += 1
                        if hand_hits >= HAND_BLOCKED:
                            break
                    continue
            return IKResult(IKStatus.SOLVED, q, ep, er, attempt, tuple(sv.joints))
        return IKResult(status, None, best_p, best_r, attempt, tuple(sv.joints), contacts)
    finally:
        world.set_positions(sv.joints, start)


def _rigid_with_tip(world: World, group: str) -> Callable[[Contact], bool]:
    """Whether a contact's moving side is rigid with the group's tip: a hand link (the
    fingers' joints are not the group's, so IK does not move them) or an object held by
    the group."""
    hand = set(world.hand_links(group))
    held = {o for o, g in world.attached().items() if g == group}

    def rigid(c: Contact) -> bool:
        return (c.body_a == world.robot_name and c.link_a in hand) or c.body_a in held

    return rigid


# ------------------------------------------------------------------ base poses


def _ref(name: str, resolve: Resolver) -> str:
    if not is_param(name):
        return name
    if resolve is None:
        raise ValueError(f"'{name}' is a skill parameter: pass resolve to bind it")
    return resolve[name] if isinstance(resolve, Mapping) else resolve(name)


def region_frame(world: World, region: BaseRegion, resolve: Resolver = None
                 ) -> tuple[float, float, float]:
    """The floor frame (x, y, yaw) of the region's ``relative_to`` object."""
    return planar(world.object_pose(_ref(region.relative_to, resolve)))


def _to_world(frame: tuple[float, float, float], x: float, y: float) -> tuple[float, float]:
    x0, y0, yaw0 = frame
    c, s = math.cos(yaw0), math.sin(yaw0)
    return x0 + c * x - s * y, y0 + s * x + c * y


def _yaw(world: World, region: BaseRegion, resolve: Resolver, frame: tuple[float, float, float],
         x: float, y: float, u: float) -> float:
    """The yaw for fraction u in [0, 1] of the region's yaw range at world (x, y)."""
    if isinstance(region.yaw, FaceYaw):
        fx, fy, _ = planar(world.object_pose(_ref(region.yaw.face, resolve)))
        yaw = math.atan2(fy - y, fx - x) + (2 * u - 1) * region.yaw.tol
    else:
        lo, hi = region.yaw
        yaw = frame[2] + lo + u * (hi - lo)
    return float(wrap_angle(yaw))


def sample_base(world: World, region: BaseRegion, rng: np.random.Generator,
                resolve: Resolver = None) -> Array:
    """A base pose (x, y, yaw) drawn uniformly from the region (``$param`` names bound
    by ``resolve``, a mapping or a callable)."""
    frame = region_frame(world, region, resolve)
    u = rng.uniform(size=3)
    x, y = _in_frame(region, float(u[0]), float(u[1]))
    wx, wy = _to_world(frame, x, y)
    return np.array([wx, wy, _yaw(world, region, resolve, frame, wx, wy, float(u[2]))])


def _in_frame(region: BaseRegion, u: float, v: float) -> tuple[float, float]:
    """The point of the region (in its frame) at fractions u, v in [0, 1]: along x and y
    of a box; for an annulus, u of its area outwards (uniform over the area) and v of
    the turn from -pi."""
    if region.radius is not None:
        lo, hi = region.radius
        r = math.sqrt(lo * lo + u * (hi * hi - lo * lo))
        a = -math.pi + 2.0 * math.pi * v
        return r * math.cos(a), r * math.sin(a)
    assert region.x is not None and region.y is not None
    return (region.x[0] + u * (region.x[1] - region.x[0]),
            region.y[0] + v * (region.y[1] - region.y[0]))


def base_grid(world: World, region: BaseRegion, resolve: Resolver = None, *,
              n: tuple[int, int, int] = (5, 5, 5)) -> Array:
    """Base poses on a regular grid over the region, boundaries included: (N, 3)."""
    frame = region_frame(world, region, resolve)
    out = []
    if region.radius is None:
        assert region.x is not None and region.y is not None
        pts = [(float(x), float(y)) for x in np.linspace(*region.x, n[0])
               for y in np.linspace(*region.y, n[1])]
    else:   # the turn is closed: its last angle would repeat the first
        pts = [_in_frame(region, float(a), float(b)) for a in np.linspace(0.0, 1.0, n[0])
               for b in np.linspace(0.0, 1.0, n[1], endpoint=False)]
    for x, y in pts:
        wx, wy = _to_world(frame, x, y)
        for u in np.linspace(0.0, 1.0, n[2]):
            out.append((wx, wy, _yaw(world, region, resolve, frame, wx, wy, float(u))))
    return np.array(out)


def base_and_arm_ik(world: World, region: BaseRegion, group: str, target_pos: ArrayLike,
                    target_quat: ArrayLike, tol_xyz: float, tol_rpy: float,
                    rng: np.random.Generator, *, resolve: Resolver = None,
                    tool: tuple[str, str] | None = None, max_bases: int = 20,
                    max_restarts: int = 10, ignore: frozenset[str] = frozenset()
                    ) -> BaseIKResult:
    """Sample base poses in the region until one is collision-free (arm as it is) and
    the arm reaches the target from it. The world target stays put: it is relative to
    objects, not to the robot."""
    base = world.group_joints("base")
    start = world.get_positions(base)
    last: IKResult | None = None
    try:
        for i in range(1, max_bases + 1):
            b = sample_base(world, region, rng, resolve)
            if not world.checker.is_valid(base, b):
                continue
            last = ik(world, group, target_pos, target_quat, tol_xyz, tol_rpy, rng,
                      tool=tool, max_restarts=max_restarts, ignore=ignore)
            if last.ok:
                return BaseIKResult(IKStatus.SOLVED, b, last.q, i, last)
        status = IKStatus.BASE_COLLISION if last is None else last.status
        return BaseIKResult(status, None, None, max_bases, last)
    finally:
        world.set_positions(base, start)


__all__ = ["BaseIKResult", "IKResult", "IKStatus", "base_and_arm_ik", "base_grid", "fk", "ik",
           "region_frame", "sample_base", "tool_pose"]
