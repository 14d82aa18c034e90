"""The physics world of a simulation: the "truth" the plan is executed in.

Why a world of its own (beside the planning World of ``tasp_cli.world``): planning
needs static bodies and swapped static models; execution needs mass, gravity, real
joints and grasps that can slip. Here:

- movable objects are dynamic bodies with their problem ``mass`` (bodies.py);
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

import contextlib
import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.simulate.bodies import DynamicBuilder, fixed_constraint, joint_index
from tasp_cli.world._pb import p, quiet
from tasp_cli.world.robot import RobotBody, load_robot, start_configuration
from tasp_cli.world.transforms import PoseT, as_pose, compose, invert, pose_from

if TYPE_CHECKING:
    from tasp_cli.manifest.load import LoadedProblem

HZ = 240
DT = 1.0 / HZ
#: Motor force that makes a robot joint effectively rigid (N or N m).
RIGID = 1e5
#: A grasp constraint's strength, N: far above what any skill here pulls with.
GRASP_FORCE = 2000.0
PARK_Z = -1000.0


@dataclass
class SimObject:
    """One problem object in the physics world."""

    name: str
    spec: Any                              # tasp_cli.manifest.problem.WorldObject
    body: int
    model: str = ""                        # current static model ('' if none)
    mode: str = "static"                   # static | pinned | free | held | articulated
    pose: PoseT = field(default_factory=lambda: as_pose((0, 0, 0)))
    anchor: tuple[str, str | None, PoseT] | None = None   # (parent, frame, local pose)
    joint: int = -1                        # sim-model joint index
    link: int = -1                         # the link that joint moves
    static_bodies: dict[str, int] = field(default_factory=dict)

    @property
    def sim_model(self) -> Any:
        return self.spec.sim_model

    @property
    def dynamic(self) -> bool:
        return self.mode in ("pinned", "free", "held")


@dataclass
class Hold:
    obj: str
    group: str
    tip: int                               # robot link index
    local: PoseT                           # object pose in the tip link frame
    constraint: int


class PhysicsWorld:
    """Robot and objects of one problem, with gravity, in a PyBullet DIRECT client."""

    def __init__(self, lp: LoadedProblem) -> None:
        with quiet():
            self.client: int = p.connect(p.DIRECT)
        self._finalizer = weakref.finalize(self, _disconnect, self.client)
        try:
            self._build(lp)
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ build
    def _build(self, lp: LoadedProblem) -> None:
        cid = self.client
        self.problem = lp
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        p.setTimeStep(DT, physicsClientId=cid)
        spec = lp.manifest.model.robot
        self.spec = spec
        self.rb: RobotBody = load_robot(cid, lp.manifest.resolve(spec.urdf), spec)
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
            pose = pose_from(start.pose.xyz, start.pose.rpy, start.pose.quat)
            com = compose(pose, self.rb.base_inertial)
            p.resetBasePositionAndOrientation(self.robot, com[0].tolist(), com[1].tolist(),
                                              physicsClientId=cid)
        q0 = start_configuration(spec, start)
        self.set_positions(list(q0), list(q0.values()))
        self.lock()
        self.builder = DynamicBuilder(cid, lp.resolve)
        self.objects: dict[str, SimObject] = {}
        self.holds: dict[str, Hold] = {}
        self.grips: dict[str, tuple[int, int]] = {}
        self.parts: dict[str, int] = {}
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

    def _park_body(self, body: int) -> None:
        self._park += 1
        p.resetBasePositionAndOrientation(body, [0.0, 10.0 * self._park, PARK_Z], [0, 0, 0, 1],
                                          physicsClientId=self.client)

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        self._finalizer()

    def __enter__(self) -> PhysicsWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ robot
    def group_joints(self, group: str) -> list[str]:
        if group == "base" and self.rb.base_joints:
            return list(self.rb.base_joints)
        return list(self.rb.group(group).joints)

    def tip_link(self, group: str) -> str:
        tip = self.rb.group(group).tip
        if tip is None:
            raise ValueError(f"group '{group}' has no tip")
        return tip

    def gripper(self, group: str) -> tuple[list[str], list[float], list[float]]:
        """(joints, open values, closed values) of a group's gripper (empty if none)."""
        g = self.rb.group(group).gripper
        if g is None:
            return [], [], []
        return list(g.joints), [float(v) for v in g.open], [float(v) for v in g.closed]

    def _idx(self, joints: Sequence[str]) -> list[int]:
        return [self.rb.joint_index[j] for j in joints]

    def get_positions(self, joints: Sequence[str]) -> np.ndarray:
        st = p.getJointStates(self.robot, self._idx(joints), physicsClientId=self.client)
        return np.array([s[0] for s in st])

    def set_positions(self, joints: Sequence[str], values: ArrayLike) -> None:
        """Reset joints (no dynamics); held objects are carried along."""
        vals = [[float(v)] for v in np.asarray(values, dtype=float).reshape(-1)]
        p.resetJointStatesMultiDof(self.robot, self._idx(joints), vals,
                                   physicsClientId=self.client)
        if getattr(self, "holds", None):
            self._carry()

    def _carry(self) -> None:
        for h in self.holds.values():
            o = self.objects.get(h.obj)
            body = o.body if o is not None else self.parts[h.obj]
            pose = compose(self._link_frame(h.tip), h.local)
            p.resetBasePositionAndOrientation(body, pose[0].tolist(), pose[1].tolist(),
                                              physicsClientId=self.client)
            p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)

    def lock(self, joints: Sequence[str] | None = None) -> None:
        """Hold joints rigidly where they are while physics steps."""
        names = list(joints) if joints is not None else self.rb.movable_names
        idx = self._idx(names)
        p.setJointMotorControlArray(self.robot, idx, p.VELOCITY_CONTROL,
                                    targetVelocities=[0.0] * len(idx), forces=[RIGID] * len(idx),
                                    physicsClientId=self.client)

    def drive(self, joints: Sequence[str], target: ArrayLike, steps: int) -> None:
        """Move ``joints`` to ``target`` over ``steps`` physics steps with stiff velocity
        motors, so what the robot touches is pushed with the robot's real velocity."""
        idx = self._idx(joints)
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

    def _link_frame(self, link: int) -> PoseT:
        if link == -1:
            com = p.getBasePositionAndOrientation(self.robot, physicsClientId=self.client)
            return compose(as_pose(*com), invert(self.rb.base_inertial))
        s = p.getLinkState(self.robot, link, computeForwardKinematics=1,
                           physicsClientId=self.client)
        return np.array(s[4]), np.array(s[5])

    def link_pose(self, link: str) -> PoseT:
        return self._link_frame(self.rb.link(link))

    def hand_links(self, group: str) -> list[int]:
        geo = set(self.rb.geometric)
        return [k for k in sorted(self.rb.gripper_links(group)) if k in geo]

    # ------------------------------------------------------------------ objects
    def body_of(self, name: str) -> int:
        if name in self.parts:
            return self.parts[name]
        return self.objects[name].body

    def object_pose(self, name: str) -> PoseT:
        if name in self.parts:
            return as_pose(*p.getBasePositionAndOrientation(self.parts[name],
                                                            physicsClientId=self.client))
        o = self.objects[name]
        if o.mode in ("free", "held"):
            o.pose = as_pose(*p.getBasePositionAndOrientation(o.body,
                                                              physicsClientId=self.client))
        return o.pose[0].copy(), o.pose[1].copy()

    def set_object_pose(self, name: str, pose: PoseT) -> None:
        """Move an object that nothing holds (perturbation); dependents follow."""
        o = self.objects[name]
        if o.mode == "held":
            raise ValueError(f"'{name}' is held")
        o.anchor = None
        if o.mode == "articulated":
            com = compose(pose, as_pose(*p.getDynamicsInfo(o.body, -1,
                                                           physicsClientId=self.client)[3:5]))
            p.resetBasePositionAndOrientation(o.body, com[0].tolist(), com[1].tolist(),
                                              physicsClientId=self.client)
            o.pose = as_pose(*pose)
        else:
            self._place(o, pose)
        self._repose_dependents(name)

    def _place(self, o: SimObject, pose: PoseT) -> None:
        o.pose = as_pose(*pose)
        p.resetBasePositionAndOrientation(o.body, o.pose[0].tolist(), o.pose[1].tolist(),
                                          physicsClientId=self.client)
        if o.dynamic:
            p.resetBaseVelocity(o.body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)

    def _anchored(self, anchor: tuple[str, str | None, PoseT]) -> PoseT:
        parent, frame, local = anchor
        ref = self.frame_pose(parent, frame) if frame else self.object_pose(parent)
        return compose(ref, local)

    def _repose_dependents(self, parent: str) -> None:
        for o in self.objects.values():
            if o.anchor is None or o.anchor[0] != parent or o.mode != "pinned":
                continue
            frame = o.anchor[1]
            if frame is not None and frame not in self.frames(parent):
                continue
            self._place(o, self._anchored(o.anchor))
            self._repose_dependents(o.name)

    def frames(self, name: str) -> dict[str, Any]:
        o = self.objects[name]
        out = dict(o.spec.frames)
        if o.spec.models is not None:
            out.update(o.spec.models[self.model_of(name)].frames)
        return out

    def frame_pose(self, name: str, frame: str) -> PoseT:
        """A named frame of an object. On a sim model the frame of the nearest static
        model is carried by the moving link from that model's joint value to now."""
        o = self.objects[name]
        frames = self.frames(name)
        if frame not in frames:
            raise KeyError(f"object '{name}' has no frame '{frame}'")
        f = frames[frame]
        nominal = compose(self.object_pose(name), pose_from(f.xyz, f.rpy))
        if o.mode != "articulated":
            return nominal
        model = self.model_of(name)
        theta_m = float(o.sim_model.states[model])
        theta, _ = self.joint_state(name)
        now = self._link_at(o, theta)
        then = self._link_at(o, theta_m)
        return compose(compose(now, invert(then)), nominal)

    def _link_at(self, o: SimObject, theta: float) -> PoseT:
        cur, vel = self.joint_state(o.name)
        p.resetJointState(o.body, o.joint, theta, 0.0, physicsClientId=self.client)
        s = p.getLinkState(o.body, o.link, computeForwardKinematics=1,
                           physicsClientId=self.client)
        p.resetJointState(o.body, o.joint, cur, vel, physicsClientId=self.client)
        return np.array(s[4]), np.array(s[5])

    def joint_state(self, name: str) -> tuple[float, float]:
        o = self.objects[name]
        s = p.getJointState(o.body, o.joint, physicsClientId=self.client)
        return float(s[0]), float(s[1])

    def model_of(self, name: str) -> str:
        """The current static model; for a sim model, the state nearest its joint."""
        o = self.objects[name]
        if o.mode != "articulated":
            return o.model
        theta, _ = self.joint_state(name)
        states = o.sim_model.states
        return min(states, key=lambda s: abs(float(states[s]) - theta))

    def set_model(self, name: str, state: str) -> None:
        """Switch a static model (an object without a sim model); pinned dependents and
        a holding constraint follow."""
        o = self.objects[name]
        if o.mode == "articulated":
            raise ValueError(f"'{name}' moves by its sim model's joint, not by switching")
        if o.spec.models is None or state not in o.spec.models:
            raise KeyError(f"object '{name}' has no static model '{state}'")
        if state == o.model:
            return
        pose = self.object_pose(name)
        if o.static_bodies:
            self._park_body(o.body)
            o.body = o.static_bodies[state]
            o.model = state
            self._place(o, pose)
        else:
            hold = self.holds.get(name)
            if hold is not None:
                p.removeConstraint(hold.constraint, physicsClientId=self.client)
            p.removeBody(o.body, physicsClientId=self.client)
            o.body = self.builder.build_dynamic(o.spec.models[state].shapes, o.spec.mass, pose)
            o.model = state
            if hold is not None:
                hold.constraint = fixed_constraint(self.client, self.robot, hold.tip, o.body,
                                                   -1, GRASP_FORCE)
        self._repose_dependents(name)

    def add_part(self, name: str, shapes: Sequence[Any], mass: float, pose: PoseT) -> int:
        """A released part (a lid) as a free dynamic body."""
        body = self.builder.build_dynamic(shapes, mass, pose)
        self.parts[name] = body
        return body

    # ------------------------------------------------------------------ grasps
    def attach(self, name: str, group: str) -> None:
        """Weld ``name`` to the group's tip where it is now."""
        if name in self.holds:
            raise ValueError(f"'{name}' is already held by '{self.holds[name].group}'")
        body = self.body_of(name)
        tip = self.rb.link(self.tip_link(group))
        local = compose(invert(self._link_frame(tip)), self.object_pose(name))
        c = fixed_constraint(self.client, self.robot, tip, body, -1, GRASP_FORCE)
        self.holds[name] = Hold(name, group, tip, local, c)
        if name in self.objects:
            o = self.objects[name]
            o.mode, o.anchor = "held", None
        for link in self.hand_links(group):
            for k in range(-1, p.getNumJoints(body, physicsClientId=self.client)):
                p.setCollisionFilterPair(self.robot, body, link, k, 0, physicsClientId=self.client)

    def detach(self, name: str) -> None:
        """Let go: the object is free and falls where physics takes it."""
        h = self.holds.pop(name)
        p.removeConstraint(h.constraint, physicsClientId=self.client)
        body = self.body_of(name)
        for link in self.hand_links(h.group):
            for k in range(-1, p.getNumJoints(body, physicsClientId=self.client)):
                p.setCollisionFilterPair(self.robot, body, link, k, 1, physicsClientId=self.client)
        if name in self.objects:
            self.objects[name].mode = "free"

    def grip(self, group: str, name: str, reach: float) -> bool:
        """Weld the tip to the nearest link of ``name`` within ``reach`` (a handle)."""
        body = self.body_of(name)
        hand = self.hand_links(group)
        near = [c for link in hand for c in p.getClosestPoints(
            self.robot, body, reach, linkIndexA=link, physicsClientId=self.client)]
        if not near:
            return False
        link = min(near, key=lambda c: c[8])[4]
        tip = self.rb.link(self.tip_link(group))
        c = fixed_constraint(self.client, self.robot, tip, body, link, GRASP_FORCE)
        self.grips[group] = (c, body)
        for h in hand:
            for k in range(-1, p.getNumJoints(body, physicsClientId=self.client)):
                p.setCollisionFilterPair(self.robot, body, h, k, 0, physicsClientId=self.client)
        return True

    def ungrip(self, group: str) -> None:
        c, body = self.grips.pop(group)
        p.removeConstraint(c, physicsClientId=self.client)
        for h in self.hand_links(group):
            for k in range(-1, p.getNumJoints(body, physicsClientId=self.client)):
                p.setCollisionFilterPair(self.robot, body, h, k, 1, physicsClientId=self.client)

    def held(self) -> dict[str, str]:
        return {n: h.group for n, h in self.holds.items()}

    def grasp_local(self, name: str) -> PoseT:
        """The held object's pose in the tip frame, as the physics has it now."""
        h = self.holds[name]
        return compose(invert(self._link_frame(h.tip)), self.object_pose(name))

    def free(self, name: str) -> None:
        o = self.objects[name]
        if o.mode == "pinned":
            o.mode, o.anchor = "free", None

    def pin(self, name: str) -> None:
        o = self.objects[name]
        if o.mode == "free":
            o.pose = self.object_pose(name)
            o.mode = "pinned"
            self._place(o, o.pose)

    # ------------------------------------------------------------------ physics
    def step(self, n: int = 1) -> None:
        cid = self.client
        pinned = [o for o in self.objects.values() if o.mode == "pinned"]
        for _ in range(n):
            p.stepSimulation(physicsClientId=cid)
            for o in pinned:
                p.resetBasePositionAndOrientation(o.body, o.pose[0].tolist(), o.pose[1].tolist(),
                                                  physicsClientId=cid)
                p.resetBaseVelocity(o.body, [0, 0, 0], [0, 0, 0], physicsClientId=cid)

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


def angle_of(quat: ArrayLike) -> float:
    """Tilt of a body's z axis from the world's, rad."""
    x, y, _, _ = np.asarray(quat, dtype=float)
    return float(2 * math.asin(min(1.0, math.sqrt(x * x + y * y))))


def _disconnect(cid: int) -> None:
    with contextlib.suppress(Exception):
        p.disconnect(physicsClientId=cid)
