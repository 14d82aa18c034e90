"""``SimContext``: the simulated robot a skill implementation drives (see
``tasp_cli.skills.protocol.SkillContext`` for the contract).

Three worlds stand behind it, each with one role: the physics world is the truth
(what moves, what touches, with what force); the mirror checks every motion for
collisions against the true poses; the belief is what the robot knows (observed
poses, its estimate of each grasp), so IK and tool frames are computed from the
belief, never from privileged truth. A skill that is wrong about where something is
finds out through the physics, as a real one would.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.simulate.coverage import Coverage
from tasp_cli.simulate.observation import Observation
from tasp_cli.skills.protocol import Motion, Pose
from tasp_cli.world.kinematics import ik
from tasp_cli.world.pathcheck import check_path
from tasp_cli.world.physics import DT, HZ, PhysicsWorld
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import as_pose, compose, pose_from


@dataclass
class RunState:
    """What outlives one step: the physics, the checking worlds, coverage, memory."""

    sim: PhysicsWorld
    mirror: World
    belief: World
    coverage: Coverage = field(default_factory=Coverage)
    memory: dict[str, Any] = field(default_factory=dict)
    sim_time: float = 0.0


class SimContext:
    """One step's view of the simulated robot (implements SkillContext)."""

    def __init__(self, run: RunState, *, skill: str, args: dict[str, str],
                 params: dict[str, Any], group: str | None, tool: tuple[str, str] | None,
                 changes: list[dict[str, Any]], segment: tuple[list[str], np.ndarray] | None,
                 rng: np.random.Generator, obs: Observation, named: frozenset[str],
                 files: Any, termination: Pose | None = None,
                 trajectory: str | None = None,
                 initiation: tuple[Pose, float, float] | None = None,
                 termination_tol: tuple[float, float] | None = None) -> None:
        self.run = run
        self.skill, self.args, self.params = skill, args, params
        self.group, self.tool, self.changes, self.segment = group, tool, changes, segment
        self.termination, self.trajectory = termination, trajectory
        self.initiation, self.termination_tol = initiation, termination_tol
        self.rng = rng
        self.state = run.memory
        self.obs = obs
        self.named = named
        self._files = files
        self._grazable: frozenset[str] | None = None

    # ------------------------------------------------------------------ files
    def resolve_file(self, rel: str) -> Path:
        return Path(self._files(rel))

    # ------------------------------------------------------------------ robot
    @property
    def sim(self) -> PhysicsWorld:
        return self.run.sim

    def joints(self, group: str) -> list[str]:
        return self.sim.group_joints(group)

    def positions(self, joints: Sequence[str]) -> np.ndarray:
        return self.sim.get_positions(joints)

    def _sync_belief_joints(self) -> None:
        names = self.sim.rb.movable_names
        self.run.belief.set_positions(names, self.sim.get_positions(names))

    def tool_pose(self, group: str, tool: tuple[str, str] | None = None,
                  q: ArrayLike | None = None) -> Pose:
        """The tip (or a held tool frame) where the robot believes it is: exact joints,
        the grasp as perceived; with ``q``, where it would be with the group there."""
        self._sync_belief_joints()
        from tasp_cli.world.kinematics import tool_pose

        if q is None:
            return tool_pose(self.run.belief, group, tool)
        joints = self.joints(group)
        self.run.belief.set_positions(joints, np.asarray(q, dtype=float))
        try:
            return tool_pose(self.run.belief, group, tool)
        finally:
            self._sync_belief_joints()

    def ik(self, group: str, pose: Pose, *, tool: tuple[str, str] | None = None,
           seed: ArrayLike | None = None, tol_xyz: float = 0.003, tol_rpy: float = 0.03,
           free_roll: bool = False, base: ArrayLike | None = None) -> np.ndarray | None:
        self._sync_belief_joints()
        if free_roll or base is not None:
            servo = self._free_roll_servo(group, tool, 0.05 if free_roll else 1.0)
            start = None if seed is None else np.asarray(seed, dtype=float)
            q, ep, er = servo.solve(pose[0], pose[1], iters=40, tol=0.5 * tol_xyz, seed=start,
                                    base=None if base is None else np.asarray(base, float))
            return q if ep <= tol_xyz and er <= tol_rpy else None
        r = ik(self.run.belief, group, pose[0], pose[1], tol_xyz, tol_rpy, self.rng, tool=tool,
               seed=seed, max_restarts=3, check_collisions=False)
        return np.asarray(r.q) if r.ok and r.q is not None else None

    def _free_roll_servo(self, group: str, tool: tuple[str, str] | None,
                         roll_weight: float = 0.05) -> Any:
        """An arm-only solver whose roll about the tool's x axis is soft; the freedom is
        spent keeping the joints off their limits. Cached per group and tool (the grasp
        it uses is the belief's, fixed while the tool is held)."""
        from tasp_cli.simulate.wholebody import TipServo
        from tasp_cli.world.kinematics import tool_offset

        key = (group, tool, roll_weight)
        cache = self.__dict__.setdefault("_servos", {})
        if key not in cache:
            servo = TipServo(self, group, posture=0.1, with_base=False, roll_weight=roll_weight,
                             tool=tool_offset(self.run.belief, group, tool))
            servo.rest = 0.5 * (servo.lo + servo.hi)
            cache[key] = servo
        return cache[key]

    def _allowed(self) -> frozenset[str]:
        return self.named | frozenset(self.run.mirror.attached())

    def check(self, joints: Sequence[str], path: np.ndarray) -> tuple[int, list[str]] | None:
        """Collisions of a path against the true world (mirror, then sim-only bodies)."""
        m = self.run.mirror
        m.set_positions(self.sim.rb.movable_names, self.sim.get_positions(
            self.sim.rb.movable_names))
        extra_bodies = self.sim.sim_only()
        allowed = self._allowed()

        def extra(q: np.ndarray) -> list[str]:
            if not any(n not in allowed for n in extra_bodies):
                return []
            self.sim.set_positions(joints, q)
            return self.sim.robot_hits(extra_bodies, allowed)

        if self._grazable is None:
            self._grazable = m.supports(frozenset(self.named))
        return check_path(m, joints, path, allowed, frozenset(extra_bodies) & set(
            m.object_names()), extra if extra_bodies else None, grazable=self._grazable)

    def move(self, joints: Sequence[str], path: ArrayLike) -> Motion:
        pts = np.asarray(path, dtype=float)
        if pts.ndim != 2 or len(pts) == 0:
            return Motion(True)
        hit = self.check(joints, pts)
        if hit is not None:
            i, names = hit
            self.sim.set_positions(joints, pts[i])
            return Motion(False, f"collides with {', '.join(names)} after waypoint {i}",
                          tuple(names))
        if self.sim.on_pose is not None:   # a recorder samples the path it teleports along
            for q in pts:
                self.sim.set_positions(joints, q)
                self.sim.on_pose()
        self.sim.set_positions(joints, pts[-1])
        return Motion(True)

    def collides(self, joints: Sequence[str], q: ArrayLike) -> tuple[str, ...]:
        before = self.sim.get_positions(joints)
        try:
            hit = self.check(joints, np.asarray([q], dtype=float))
        finally:             # checking against sim-only bodies poses the physics robot
            self.sim.set_positions(joints, before)
        return () if hit is None else tuple(hit[1])

    def self_collides(self, joints: Sequence[str], q: ArrayLike) -> bool:
        m = self.run.mirror
        names = self.sim.rb.movable_names
        m.set_positions(names, self.sim.get_positions(names))
        m.set_positions(list(joints), np.asarray(q, dtype=float))
        try:
            return any(c.body_a == c.body_b == m.robot_name for c in m.checker.contacts())
        finally:
            m.set_positions(names, self.sim.get_positions(names))

    def drive(self, joints: Sequence[str], target: ArrayLike, duration: float) -> Motion:
        q1 = np.asarray(target, dtype=float)
        hit = self.check(joints, np.array([self.sim.get_positions(joints), q1]))
        if hit is not None:
            return Motion(False, f"collides with {', '.join(hit[1])}", tuple(hit[1]))
        n = max(1, round(duration * HZ))
        self.sim.drive(joints, q1, n)
        self.run.sim_time += n * DT
        return Motion(True)

    def cartesian(self, group: str, pose0: Pose, pose1: Pose, tool: tuple[str, str] | None,
                  step: float = 0.01, tol_xyz: float = 0.003) -> np.ndarray | None:
        """IK along a straight tool line (seeded waypoint to waypoint), or None."""
        from tasp_cli.world.transforms import slerp

        joints = self.joints(group)
        dist = float(np.linalg.norm(pose1[0] - pose0[0]))
        ang = 2 * math.acos(min(1.0, abs(float(np.dot(pose0[1], pose1[1])))))
        n = max(1, int(np.ceil(max(dist / step, ang / 0.05))))
        q = self.positions(joints)
        out = [q]
        for k in range(1, n + 1):
            t = k / n
            target = ((1 - t) * pose0[0] + t * pose1[0], slerp(pose0[1], pose1[1], t))
            sol = self.ik(group, target, tool=tool, seed=q, tol_xyz=tol_xyz)
            if sol is None or float(np.max(np.abs(sol - q))) > 0.35:
                return None
            q = sol
            out.append(q)
        return np.array(out)

    def move_tool(self, group: str, pose: Pose, *, tool: tuple[str, str] | None = None,
                  step: float = 0.01) -> Motion:
        path = self.cartesian(group, self.tool_pose(group, tool), as_pose(*pose), tool, step)
        if path is None:
            return Motion(False, "the tool cannot follow the line (out of reach)")
        return self.move(self.joints(group), path)

    def gripper(self, group: str, close: bool) -> float:
        joints, opened, closed = self.sim.gripper(group)
        if not joints:
            return 0.0
        return self.sim_gripper(joints, closed if close else opened)

    def sim_gripper(self, joints: list[str], goal: list[float]) -> float:
        """Drive gripper joints to ``goal`` at their effort limit until they stall."""
        sim = self.sim
        sim.position_motors(joints, goal)
        still = 0
        prev = sim.get_positions(joints)
        for k in range(HZ):
            sim.step(1)
            now = sim.get_positions(joints)
            still = still + 1 if float(np.max(np.abs(now - prev))) < 1e-5 else 0
            prev = now
            if still > 10 and k > 20:
                break
        self.run.sim_time += (k + 1) * DT
        sim.lock(joints)
        left = float(np.max(np.abs(np.asarray(goal) - sim.get_positions(joints))))
        self._sync_belief_joints()
        self.run.mirror.set_positions(joints, sim.get_positions(joints))
        return left

    # ------------------------------------------------------------------ objects
    def object_pose(self, name: str) -> Pose:
        if name in self.obs.poses:
            return self.obs.poses[name]
        if name in self.obs.held:
            group, local = self.obs.held[name]
            return compose(self.sim.link_pose(self.sim.tip_link(group)), local)
        return self.sim.object_pose(name)

    def frame_pose(self, name: str, frame: str) -> Pose:
        o = self.sim.objects[name]
        if o.mode == "articulated":
            return self.sim.frame_pose(name, frame)
        f = self.sim.frames(name)[frame]
        return compose(self.object_pose(name), pose_from(f.xyz, f.rpy))

    def extent(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        from tasp_cli.simulate.coverage import shape_corners, shapes_of

        spec = self.sim.problem.model.objects[name]
        o = self.sim.objects[name]
        shapes = spec.models[o.model].shapes if spec.models and o.model else shapes_of(spec)
        pts = np.vstack([shape_corners(sh) for sh in shapes])
        return pts.min(axis=0), pts.max(axis=0)

    def grip(self, group: str, name: str, reach: float = 0.05) -> bool:
        return self.sim.grip(group, name, reach)

    def ungrip(self, group: str) -> None:
        self.sim.ungrip(group)

    def hand_contacts(self, group: str, name: str) -> int:
        links = self.sim.robot_links_near(name, 0.002)
        return len(links & set(self.sim.hand_link_indices(group)))

    def attach(self, name: str, group: str) -> None:
        self.sim.attach(name, group)
        local = self.sim.grasp_local(name)
        for w in (self.run.mirror, self.run.belief):
            if name in w.object_names() and name not in w.attached():
                w.attach(name, group, local)

    def detach(self, name: str) -> None:
        self.sim.detach(name)
        for w in (self.run.mirror, self.run.belief):
            if name in w.attached():
                w.detach(name)

    def release_object(self, name: str) -> None:
        self.sim.free(name)

    def settle(self, names: Sequence[str]) -> bool:
        before = self.run.sim_time
        ok = self.sim.settle(list(names))
        self.run.sim_time = before + 2.0 if not ok else before + 0.5
        for name in names:
            if name in self.run.mirror.object_names() and name not in self.sim.holds:
                pose = self.sim.object_pose(name)
                for w in (self.run.mirror, self.run.belief):
                    if name not in w.attached():
                        w.set_object_pose(name, pose[0], pose[1])
        return ok

    def step(self, n: int = 1) -> None:
        self.sim.step(n)
        self.run.sim_time += n * DT

    def normal_force(self, a: str, b: str) -> float:
        return self.sim.normal_force(a, b)

    def in_contact(self, a: str, b: str, distance: float = 0.002) -> bool:
        return bool(self.sim.contact_points(a, b, distance))

    def mark_coverage(self, tool_object: str, surface: str) -> float:
        cov = self.run.coverage
        if self.in_contact(tool_object, surface):
            objs = self.sim.problem.model.objects
            cov.mark(surface, objs[surface], self.sim.object_pose(surface), objs[tool_object],
                     self.sim.object_pose(tool_object))
        frac = cov.fraction(surface)
        self.state.setdefault("coverage", {})[surface] = frac
        return frac

    def coverage(self, surface: str) -> float:
        return self.run.coverage.fraction(surface)

    def apply_changes(self, kinds: Sequence[str] = ("model", "release")) -> None:
        from tasp_cli.simulate.effects import apply_change

        for ch in self.changes:
            if ch["kind"] in kinds:
                apply_change(self, ch)

    def door_env(self, name: str, *, closed: str, open_: str) -> Any:
        from tasp_cli.simulate.wholebody import RobotDoorEnv

        if self.group is None:
            raise ValueError("a door skill needs an arm group")
        return RobotDoorEnv(self, name, self.group, closed=closed, open_=open_)

    def servo(self, tool: tuple[str, str] | None = None, *, free_roll: bool = False,
              posture: float = 0.0, base: bool = True, centre: bool = False) -> Any:
        from tasp_cli.simulate.wholebody import TipServo
        from tasp_cli.world.kinematics import tool_offset

        if self.group is None:
            raise ValueError("the servo needs an arm group")
        self._sync_belief_joints()
        offset = tool_offset(self.run.belief, self.group, tool) if tool else None
        servo = TipServo(self, self.group, posture, tool=offset, with_base=base,
                         roll_weight=0.2 if free_roll else 1.0)
        if centre:
            servo.rest = 0.5 * (servo.lo + servo.hi)
        return servo


__all__ = ["RunState", "SimContext"]
