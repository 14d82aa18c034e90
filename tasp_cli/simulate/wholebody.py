"""Whole-body tip control: the arm reaches, the base follows when the arm cannot.

Why: door skills move the tip along arcs longer than an arm's reach (a 0.9 m door leaf
swings its handle through 1.3 m), so a routine that pushes or carries a door must move
the base too, as a mobile manipulator's vendor controller does. :class:`TipServo` is a
weighted damped-least-squares IK over base and arm joints (the base weighs little, so
it moves only as much as the arm needs), solved in the belief world and executed in
the physics world with stiff motors while physics steps, so the door is pushed with
the robot's real velocity. Every move is checked against the fixed world first.

:class:`RobotDoorEnv` is the ``DoorEnvLike`` of ``tasp_cli.skills.learned_policy``
driving this whole robot: a planar tip-velocity command becomes a servo target.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from tasp_cli.skills.protocol import Motion, Pose
from tasp_cli.world.transforms import (
    as_pose,
    compose,
    invert,
    quat_conj,
    quat_mul,
    rotation_vector,
    yaw_quat,
)

if TYPE_CHECKING:
    from tasp_cli.simulate.context import SimContext

#: DLS weight of the base joints relative to the arm's (small: the arm moves first).
BASE_WEIGHT = 0.08
#: How far the servo keeps arm joints from their limits, rad.
LIMIT_MARGIN = 0.12
#: Pull of the arm towards its starting posture (per iteration, in the null space), for
#: long pushes where the base must walk with the hand (the door env).
POSTURE_GAIN = 0.03


class TipServo:
    """Whole-body tip targets for one arm group (base included when it is planar and
    ``with_base``). ``tool`` is a frame in the tip frame to position instead of the tip;
    ``roll_weight`` below 1 makes rotation about the tool's x axis soft (a pad pressed
    flat may turn about its normal), which keeps a 6-DoF arm out of wrist singularities
    by using that freedom."""

    def __init__(self, ctx: SimContext, group: str, posture: float = 0.0, *,
                 with_base: bool = True, tool: Pose | None = None,
                 roll_weight: float = 1.0) -> None:
        self.ctx = ctx
        self.posture = posture
        self.roll_weight = roll_weight
        self.tool = tool
        sim = ctx.sim
        self.group = group
        base = sim.group_joints("base") if sim.rb.planar and with_base else []
        self.joints = base + sim.group_joints(group)
        self.weights = np.array([BASE_WEIGHT] * len(base) + [1.0] * (len(self.joints)
                                                                    - len(base)))
        self.tip = sim.rb.link(sim.tip_link(group))
        self.belief = ctx.run.belief
        self.cols = [sim.rb.movable_names.index(j) for j in self.joints]
        lo, hi = self.belief.joint_limits(self.joints)
        self.wrap = (hi - lo) >= 2 * np.pi - 1e-9
        # keep clear of the limits (a straight elbow is a singularity the arm cannot
        # back out of): near them the base has to move instead
        margin = np.minimum(LIMIT_MARGIN, (hi - lo) / 4) if with_base else 0.0
        self.lo, self.hi = lo + margin, hi - margin
        self.arm = np.array([j not in base for j in self.joints])
        self.rest = sim.get_positions(self.joints)
        #: iterations of a solve the posture pull acts in (None: all; 1: a gentle pull
        #: per control step, for servoing)
        self.posture_iters: int | None = None
        #: joint velocities are basis @ (free coordinates): identity, or a base that
        #: may only sidestep along one direction (see :meth:`sidestep`)
        self.basis = np.eye(len(self.joints))

    def sidestep(self, direction: np.ndarray) -> None:
        """Let the base move only along a horizontal world direction, not turn (a robot
        wiping a board steps along it, never towards it)."""
        nb = int((~self.arm).sum())
        if nb != 3:
            return
        d = np.asarray(direction, dtype=float)[:2]
        d = d / (np.linalg.norm(d) or 1.0)
        basis = np.zeros((len(self.joints), len(self.joints) - 2))
        basis[0, 0], basis[1, 0] = d
        basis[3:, 1:] = np.eye(len(self.joints) - 3)
        self.basis = basis

    def tip_pose(self) -> Pose:
        return self.ctx.sim.link_pose(self.ctx.sim.tip_link(self.group))

    def solve(self, pos: np.ndarray, quat: np.ndarray | None, *, iters: int = 40,
              tol: float = 1e-3, seed: np.ndarray | None = None,
              base: np.ndarray | None = None) -> tuple[np.ndarray, float, float]:
        """Joint values near the current ones (or ``seed``) putting the tip (or tool) at
        the target, position only when ``quat`` is None; also the remaining position and
        rotation errors (rotation about a soft roll axis not counted). ``base`` solves as
        if the planar base stood there (an arm-only servo planning a sidestep). Solved on
        the belief world's robot with raw joint resets (the hot loop), which is restored."""
        w = self.belief
        names = self.ctx.sim.rb.movable_names
        full = self.ctx.sim.get_positions(names)
        if base is not None and self.ctx.sim.rb.base_joints:
            for j, v in zip(self.ctx.sim.rb.base_joints, base, strict=True):
                full[names.index(j)] = float(v)
        all_idx = [self.ctx.sim.rb.joint_index[n] for n in names]
        idx = [all_idx[c] for c in self.cols]
        saved = w.raw_positions(all_idx)
        w.reset_raw(all_idx, full)
        q = full[self.cols].copy() if seed is None else np.asarray(seed, dtype=float).copy()
        err_p = err_r = np.inf
        off = self.tool if self.tool is not None else as_pose((0.0, 0.0, 0.0))
        offset = (off[0].tolist(), off[1].tolist())
        target = np.asarray(pos, dtype=float)
        goal_q = None if quat is None else np.asarray(quat, dtype=float)
        for it in range(iters):
            w.reset_raw(idx, q)
            full[self.cols] = q
            at = w.tool_jacobian(self.tip, offset, full.tolist())
            e_p = target - at.pos
            err_p = float(np.linalg.norm(e_p))
            soft = None
            if goal_q is not None:
                axis = at.rot[:, 0]
                soft = np.eye(3) - (1.0 - self.roll_weight) * np.outer(axis, axis)
                e_r = soft @ rotation_vector(quat_mul(goal_q, quat_conj(at.quat)))
                err_r = float(np.linalg.norm(e_r - self.roll_weight * axis * (axis @ e_r)))
                err = np.concatenate([e_p, 0.5 * e_r])
            else:
                err = e_p
            if err_p < tol and (goal_q is None or err_r < 5 * tol):
                break
            jac = at.linear[:, self.cols]
            if soft is not None:
                jac = np.vstack([jac, 0.5 * soft @ at.angular[:, self.cols]])
            q = self._update(q, it, err, jac)
        w.reset_raw(all_idx, saved)
        return q, err_p, (0.0 if goal_q is None else err_r)

    def _update(self, q: np.ndarray, it: int, err: np.ndarray, jac: np.ndarray) -> np.ndarray:
        """One damped least-squares step of :meth:`solve` in the active basis."""
        jac = jac @ self.basis
        wts = np.abs(self.basis.T) @ self.weights
        wj = jac * wts
        pinv = (wts[:, None] * jac.T) @ np.linalg.inv(wj @ jac.T + 1e-4 * np.eye(len(err)))
        du = pinv @ err
        if self.posture and (self.posture_iters is None or it < self.posture_iters):
            # the arm keeps a posture in the task's null space: for long pushes the
            # base walks instead of the arm stretching into a singularity
            rest = self.basis.T @ np.where(self.arm, self.rest - q, 0.0)
            du += (np.eye(len(du)) - pinv @ jac) @ (self.posture * rest)
        dq = self.basis @ du
        step = float(np.max(np.abs(dq)))
        if step > 0.2:
            dq *= 0.2 / step
        q = q + dq
        # turning joints stay continuous (near where they are), the others in limits
        return np.where(self.wrap, q, np.clip(q, self.lo, self.hi))

    def goto(self, pos: np.ndarray, quat: np.ndarray | None, duration: float,
             tol: float = 0.01) -> Motion:
        """Servo the tip to a target over ``duration`` s (physics stepping)."""
        q, err, _ = self.solve(pos, quat)
        if err > tol:
            return Motion(False, f"the tip cannot reach the target ({err:.3f} m short)")
        return self.ctx.drive(self.joints, q, duration)


class RobotDoorEnv:
    """``DoorEnvLike`` over the whole robot: planar tip velocities in the hinge frame."""

    def __init__(self, ctx: SimContext, door: str, group: str, *, closed: str,
                 open_: str) -> None:
        from tasp_cli.skills.door_sim import DoorEnv, DoorSpec

        self.ctx = ctx
        self.door = door
        spec = DoorSpec.from_problem(ctx.sim.problem, door, closed=closed, open_=open_)
        with DoorEnv(spec) as probe:
            self.geometry: Any = probe.geometry
        self.hinge = ctx.sim.object_pose(door)
        self.servo = TipServo(ctx, group, posture=POSTURE_GAIN)
        tip = self.servo.tip_pose()
        self.z = float(tip[0][2])
        self._target = self.tip_position()
        self._v = np.zeros(2)
        self.failure = ""

    def _to_hinge(self, xyz: np.ndarray) -> np.ndarray:
        return compose(invert(self.hinge), as_pose(xyz))[0]

    def door_state(self) -> tuple[float, float]:
        return self.ctx.sim.joint_state(self.door)

    def tip_position(self) -> np.ndarray:
        return self._to_hinge(self.servo.tip_pose()[0])[:2]

    def set_tip_velocity(self, v: np.ndarray) -> None:
        self._v = np.asarray(v, dtype=float)[:2]

    def heading(self, tip: np.ndarray) -> np.ndarray:
        """The hand's orientation for a planar push: level, pointing from the tip at
        the nearest point of the leaf, so the hand stays on the tip's side of it (the
        policy models the tool as a ball; the hand is a stick behind the tip)."""
        theta, _ = self.door_state()
        e_u, _ = self.geometry.axes(theta)
        u = float(np.clip(tip @ e_u, 0.0, self.geometry.length))
        d = u * e_u - tip
        if float(np.linalg.norm(d)) < 1e-6:
            d = -self.geometry.axes(theta)[1]
        yaw = float(np.arctan2(d[1], d[0]))
        return compose(self.hinge, (np.zeros(3), yaw_quat(yaw)))[1]

    def step(self, dt: float) -> None:
        if self.failure:
            self.ctx.step(max(1, round(dt * 240)))
            return
        self._target = self._target + self._v * dt
        local = np.array([self._target[0], self._target[1], self.z - self.hinge[0][2]])
        world = compose(self.hinge, as_pose(local))[0]
        m = self.servo.goto(world, self.heading(self._target), dt, tol=0.03)
        if not m.ok:
            self.failure = m.message
            self.ctx.step(max(1, round(dt * 240)))
