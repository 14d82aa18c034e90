"""The physics world of a simulation: the "truth" the plan is executed in.

Why a world of its own (beside the planning World of scene.py): planning needs static
bodies and swapped static models; execution needs mass, gravity, real joints and grasps
that can slip. Both share the robot core (core.py: the client, group joints, tips,
joint positions, link frames); this one adds dynamics. Here:

- movable objects are dynamic bodies with their problem ``mass`` (dynamic.py);
- an articulated object with a ``sim_model`` is its URDF at the object's pose with the
  joint set to its state's value, and the joint's friction as a zero-velocity motor
  (how Bullet models joint friction); its static models are not built at all. Other
  articulated objects keep their static models, switched by scene events;
- a grasp is a ``JOINT_FIXED`` constraint between the tip link and the object, made
  at the relative pose the closing gripper left (so a poor grasp stays poor);
- the robot moves kinematically (joints reset along a trajectory) or, where contact
  matters, through stiff velocity motors tracking the commanded motion while physics
  steps (:meth:`drive`); its own collisions are checked elsewhere (mirror.py), so its
  self-collision pairs are off here.

Objects no skill is touching are *pinned*: dynamic, but put back where they are after
every physics step. Why: a problem may legitimately place an object inside a closed
static model (an eraser in a closed drawer, a solid box); simulating it there would
fire it out. An object becomes free when a gripper closes on it or lets go of it, and
is pinned again once it has settled.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.world._pb import p
from tasp_cli.world.core import RobotCore
from tasp_cli.world.dynamic import DynamicBuilder, joint_index
from tasp_cli.world.hands import HandsMixin, Hold
from tasp_cli.world.robot import load_robot, start_configuration
from tasp_cli.world.sim_objects import ObjectsMixin, SimObject
from tasp_cli.world.transforms import compose, invert, pose_from

if TYPE_CHECKING:
    from tasp_cli.manifest.load import LoadedProblem

HZ = 240
DT = 1.0 / HZ
#: Motor force that makes a robot joint effectively rigid (N or N m).
RIGID = 1e5
#: A grasp constraint's strength, N: far above what any skill here pulls with.
GRASP_FORCE = 2000.0
PARK_Z = -1000.0


class PhysicsWorld(RobotCore, ObjectsMixin, HandsMixin):
    """Robot and objects of one problem, with gravity, in a PyBullet DIRECT client."""

    #: called after every physics step while set (the demonstration recorder's sweep)
    on_step: Callable[[], None] | None = None
    #: called at every waypoint of a kinematic move while set (the same recorder)
    on_pose: Callable[[], None] | None = None

    # ------------------------------------------------------------------ build
    def _build(self, lp: LoadedProblem) -> None:
        cid = self.client
        self.problem = lp
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        p.setTimeStep(DT, physicsClientId=cid)
        spec = lp.manifest.model.robot
        self.spec = spec
        self.rb = load_robot(cid, lp.manifest.resolve(spec.urdf), spec)
        self.robot = self.rb.body
        links = [-1, *sorted(self.rb.link_name)]
        for i, a in enumerate(links):
            for b in links[i + 1:]:
                p.setCollisionFilterPair(self.robot, self.robot, a, b, 0, physicsClientId=cid)
        if self.rb.base_joints:  # the base turns freely: no limit at +-pi under motors
            p.changeDynamics(self.robot, self.rb.joint_index[self.rb.base_joints[2]],
                             jointLowerLimit=-1e6, jointUpperLimit=1e6, physicsClientId=cid)
        start = lp.model.robot
        if start.pose is not None and not self.rb.planar:
            self.place_base(pose_from(start.pose.xyz, start.pose.rpy, start.pose.quat))
        q0 = start_configuration(spec, start)
        self.set_positions(list(q0), list(q0.values()))
        self.lock()
        self.builder = DynamicBuilder(cid, lp.resolve)
        self.objects: dict[str, SimObject] = {}
        self.holds: dict[str, Hold] = {}
        self.grips: dict[str, tuple[int, int]] = {}
        self.parts: dict[str, int] = {}
        #: (body, joint, lower, upper) of every sim-model joint: its end stops (:meth:`step`)
        self.stops: list[tuple[int, int, float, float]] = []
        self._park = 0
        for name in lp.model.objects:
            self._create(name)
        self._unframe_articulations()
        for obj, held in start.holding.items():
            g = held.grasp
            tip_pose = self.link_pose(self.tip_link(held.group))
            o = self.objects[obj]
            self._place(o, compose(tip_pose, invert(pose_from(g.xyz, g.rpy, g.quat))))
            self.attach(obj, held.group)

    def _create(self, name: str) -> SimObject:
        if name in self.objects:
            return self.objects[name]
        spec = self.problem.model.objects[name]
        local = pose_from(spec.pose.xyz, spec.pose.rpy, spec.pose.quat)
        anchor = None
        pose = local
        if spec.pose.relative_to != "world":
            self._create(spec.pose.relative_to)
            anchor = (spec.pose.relative_to, spec.pose.frame, local)
            pose = self._anchored(anchor)
        if spec.models is None:
            shapes = [spec.shape] if spec.shape is not None else list(spec.shapes or [])
            if spec.movable:
                obj = SimObject(name, spec, self.builder.build_dynamic(shapes, spec.mass, pose),
                                mode="pinned")
            else:
                obj = SimObject(name, spec, self.builder.build_static(shapes, pose))
        elif spec.sim_model is not None:
            sm = spec.sim_model
            body = self.builder.load_articulated(self.problem.resolve(sm.urdf), pose)
            j = joint_index(self.client, body, sm.joint)
            info = p.getJointInfo(body, j, physicsClientId=self.client)
            p.resetJointState(body, j, float(sm.states[str(spec.state)]), 0.0,
                              physicsClientId=self.client)
            p.setJointMotorControl2(body, j, p.VELOCITY_CONTROL, targetVelocity=0.0,
                                    force=float(info[7]), physicsClientId=self.client)
            if info[8] < info[9]:
                self.stops.append((body, j, float(info[8]), float(info[9])))
            obj = SimObject(name, spec, body, str(spec.state), "articulated", joint=j, link=j)
        else:
            model = str(spec.state)
            obj = SimObject(name, spec, -1, model)
            if spec.movable:
                obj.body = self.builder.build_dynamic(spec.models[model].shapes, spec.mass, pose)
                obj.mode = "pinned"
            else:
                for m, sm in spec.models.items():
                    obj.static_bodies[m] = self.builder.build_static(sm.shapes, pose)
                obj.body = obj.static_bodies[model]
                for m, body in obj.static_bodies.items():
                    if m != model:
                        self._park_body(body)
        obj.pose, obj.anchor = pose, anchor
        self.objects[name] = obj
        return obj

    def _unframe_articulations(self) -> None:
        """A sim model turns inside fixed geometry by design (a door's hinge sits on the
        wall's centre line): its joint limits bound it, not collisions with the frame."""
        cid = self.client
        fixed = [o for o in self.objects.values() if o.mode == "static"]
        for o in self.objects.values():
            if o.mode != "articulated":
                continue
            for link in range(-1, p.getNumJoints(o.body, physicsClientId=cid)):
                for f in fixed:
                    for k in range(-1, p.getNumJoints(f.body, physicsClientId=cid)):
                        p.setCollisionFilterPair(o.body, f.body, link, k, 0, physicsClientId=cid)

    def __enter__(self) -> PhysicsWorld:
        return self

    # ------------------------------------------------------------------ robot
    def _moved(self) -> None:
        if getattr(self, "holds", None):
            self._carry()

    def _carry(self) -> None:
        for h in self.holds.values():
            o = self.objects.get(h.obj)
            body = o.body if o is not None else self.parts[h.obj]
            pose = compose(self.link_frame(h.tip), h.local)
            p.resetBasePositionAndOrientation(body, pose[0].tolist(), pose[1].tolist(),
                                              physicsClientId=self.client)
            p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)

    def lock(self, joints: Sequence[str] | None = None) -> None:
        """Hold joints rigidly where they are while physics steps."""
        names = list(joints) if joints is not None else self.rb.movable_names
        idx = self.joint_indices(names)
        p.setJointMotorControlArray(self.robot, idx, p.VELOCITY_CONTROL,
                                    targetVelocities=[0.0] * len(idx), forces=[RIGID] * len(idx),
                                    physicsClientId=self.client)

    def drive(self, joints: Sequence[str], target: ArrayLike, steps: int) -> None:
        """Move ``joints`` to ``target`` over ``steps`` physics steps with stiff velocity
        motors, so what the robot touches is pushed with the robot's real velocity."""
        idx = self.joint_indices(joints)
        q0 = self.get_positions(joints)
        q1 = np.asarray(target, dtype=float)
        n = max(1, int(steps))
        for k in range(1, n + 1):
            want = q0 + (q1 - q0) * (k / n)
            now = self.get_positions(joints)
            vel = (want - now) / DT
            p.setJointMotorControlArray(self.robot, idx, p.VELOCITY_CONTROL,
                                        targetVelocities=vel.tolist(), forces=[RIGID] * len(idx),
                                        physicsClientId=self.client)
            self.step(1)
        self.lock(joints)

    # ------------------------------------------------------------------ physics
    def step(self, n: int = 1) -> None:
        cid = self.client
        pinned = [o for o in self.objects.values() if o.mode == "pinned"]
        for _ in range(n):
            p.stepSimulation(physicsClientId=cid)
            self._end_stops()
            for o in pinned:
                p.resetBasePositionAndOrientation(o.body, o.pose[0].tolist(), o.pose[1].tolist(),
                                                  physicsClientId=cid)
                p.resetBaseVelocity(o.body, [0, 0, 0], [0, 0, 0], physicsClientId=cid)
            if self.on_step is not None:
                self.on_step()

    def _end_stops(self) -> None:
        """A sim-model joint pushed past a limit stops there, at rest.

        Why: Bullet enforces a limit as a soft constraint, and the robot's stiff motors
        can press a door a few hundredths of a radian past its closed stop; once let go,
        the constraint's correction throws it back as a swing (0.04 rad past the stop
        reopened the Spot door fully). A real door rests against its frame: the stop is
        inelastic. Joints within their limits are not touched."""
        cid = self.client
        for body, j, lo, hi in self.stops:
            q = p.getJointState(body, j, physicsClientId=cid)[0]
            if q > hi or q < lo:
                p.resetJointState(body, j, hi if q > hi else lo, 0.0, physicsClientId=cid)

    def speed(self, name: str) -> float:
        v, w = p.getBaseVelocity(self.body_of(name), physicsClientId=self.client)
        return float(np.linalg.norm(v)) + 0.1 * float(np.linalg.norm(w))

    def settle(self, names: Sequence[str], max_steps: int = 2 * HZ, *,
               tol: float = 0.005, calm: int = 24) -> bool:
        """Step until the named free bodies are at rest for ``calm`` steps; pin them."""
        still = 0
        ok = False
        for _ in range(max_steps):
            self.step(1)
            if all(self.speed(n) < tol for n in names):
                still += 1
                if still >= calm:
                    ok = True
                    break
            else:
                still = 0
        for n in names:
            if n in self.objects:
                self.pin(n)
        return ok

    def contact_points(self, a: str, b: str, distance: float = 0.0) -> list[Any]:
        """Contact points between two named things (objects, parts, or 'robot')."""
        ba = self.robot if a == "robot" else self.body_of(a)
        bb = self.robot if b == "robot" else self.body_of(b)
        if distance > 0:
            return list(p.getClosestPoints(ba, bb, distance, physicsClientId=self.client))
        return list(p.getContactPoints(ba, bb, physicsClientId=self.client))

    def normal_force(self, a: str, b: str) -> float:
        return float(sum(c[9] for c in self.contact_points(a, b)))

    def set_compliance(self, name: str, stiffness: float, damping: float) -> None:
        """Model contacts with this body as a spring-damper (a felt pad, a sponge)."""
        body = self.body_of(name)
        for link in range(-1, p.getNumJoints(body, physicsClientId=self.client)):
            p.changeDynamics(body, link, contactStiffness=stiffness, contactDamping=damping,
                             physicsClientId=self.client)

    def robot_links_near(self, name: str, distance: float) -> set[int]:
        """Robot link indices within ``distance`` of a named body (what touches it)."""
        return {c[3] for c in p.getClosestPoints(self.robot, self.body_of(name), distance,
                                                 physicsClientId=self.client)}

    def position_motors(self, joints: Sequence[str], goal: Sequence[float]) -> None:
        """Drive joints towards ``goal`` at their effort limit (at least 1) while physics
        steps: a gripper closes until what it holds stops it."""
        idx = self.joint_indices(joints)
        effort = [max(1.0, e) for e in self.joint_efforts(joints)]
        p.setJointMotorControlArray(self.robot, idx, p.POSITION_CONTROL,
                                    targetPositions=list(goal), forces=effort,
                                    physicsClientId=self.client)

    def surface_below(self, xyz: ArrayLike) -> float:
        """The height of the first surface below ``xyz`` (from 0.5 m above it) that is not
        the robot or something it holds (0 when there is none)."""
        at = np.asarray(xyz, dtype=float)
        skip = {self.robot, *(self.body_of(n) for n in self.holds)}
        end = [float(at[0]), float(at[1]), -1.0]
        start = [float(at[0]), float(at[1]), float(at[2]) + 0.5]
        for _ in range(8):
            hit = p.rayTest(start, end, physicsClientId=self.client)[0]
            if hit[0] < 0:
                return 0.0
            z = float(hit[3][2])
            if hit[0] not in skip:
                return z
            start = [float(at[0]), float(at[1]), z - 1e-3]
        return 0.0

    def sim_only(self) -> dict[str, int]:
        """Bodies that only the physics world has (sim models, released parts): the
        planning-world mirror cannot check the robot against them."""
        out = {n: o.body for n, o in self.objects.items() if o.mode == "articulated"}
        out.update(self.parts)
        return out

    def robot_hits(self, bodies: dict[str, int], allowed: frozenset[str],
                   tol: float = 1e-4) -> list[str]:
        """Names of sim-only bodies the robot (or what it holds) penetrates."""
        out = []
        holders = [self.robot] + [self.body_of(h) for h in self.holds]
        for name, body in bodies.items():
            if name in allowed or name in self.holds:
                continue
            for a in holders:
                if any(c[8] < -tol for c in p.getClosestPoints(a, body, 0.0,
                                                                physicsClientId=self.client)):
                    out.append(name)
                    break
        return out
