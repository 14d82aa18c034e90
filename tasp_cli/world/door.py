"""The door's physics: the closed-loop world CloseDoor is trained and tested in.

A PyBullet DIRECT client holds three things, all placed from the problem:

- the door's articulated ``sim_model`` URDF at the door's pose (the hinge), fixed base,
  stepped at 240 Hz with the URDF's joint damping; the URDF's joint friction becomes
  a zero-velocity motor of that torque, which is how Bullet models joint friction
  (its default motor would instead hold the door rigidly in place);
- the fixed box geometry of the problem at the tool's height (walls, the frame of the
  doorway), which stops the tool but not the door: the hinge sits on the wall's centre
  line, so the slab overlaps the wall by design and must not collide with it;
- a *stand-in for the robot's tool*: a sphere on two velocity-controlled prismatic
  joints in the hinge frame at the handle's height, force-limited like an arm's tip.

Why a stand-in and not the Spot arm: the policy is a tip-space controller, so the
planar tip is all it acts through; a sphere on force-limited motors exerts the same
contact on the slab without IK failures hiding what the policy does. The policy's side
(its geometry, speed clipping, the start-state sampler) is ``tasp_cli.skills.door_sim``,
which builds on :class:`DoorPhysics`. The door moves only by contact with the sphere:
nothing here sets the joint after :meth:`DoorPhysics.reset`.

The world is rebuilt on every :meth:`DoorPhysics.reset` (a few ms), so an episode
depends only on its start state, never on the episodes before it (Bullet keeps contact
caches).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.world._pb import p, quiet
from tasp_cli.world.transforms import Array, compose, invert, pose_from, quat_to_matrix

if TYPE_CHECKING:
    from tasp_cli.manifest.load import LoadedProblem

PHYSICS_HZ = 240


@dataclass(frozen=True)
class Box:
    """A fixed box obstacle in the world frame (centre, half extents, quaternion xyzw)."""

    name: str
    center: tuple[float, float, float]
    half: tuple[float, float, float]
    quat: tuple[float, float, float, float]


@dataclass(frozen=True)
class DoorSpec:
    """One door of a problem, as the door world needs it (world frame unless noted).

    ``handle`` is the initiation frame of the ``open`` static model in the hinge frame:
    the tool starts there, and its z is the height the tool pushes at.
    """

    urdf: Path
    joint: str
    closed: float
    open: float
    hinge_xyz: tuple[float, float, float]
    hinge_quat: tuple[float, float, float, float]
    handle: tuple[float, float, float]
    obstacles: tuple[Box, ...] = ()

    @classmethod
    def from_problem(cls, lp: LoadedProblem, door: str, *, closed: str, open_: str,
                     frame: str | None = None) -> DoorSpec:
        """Read door ``door`` of a loaded problem; obstacles are its fixed boxes.

        ``closed`` and ``open_`` name the door's static models (and ``sim_model``
        states) that play those roles, as a skill's model change says (``from`` and
        ``to``); nothing here assumes their names. ``frame`` is the frame of the
        ``open_`` model the stand-in tool starts at (the skill's initiation frame); None
        when the robot's own tip drives the door and no stand-in is needed (the handle
        is then the hinge's origin).

        Obstacles are the box shapes of fixed objects posed in the world frame (walls,
        the board) that reach the tool's height; other shapes are left out, so a problem
        with, say, a cylinder beside the door would need this extended.
        """
        objects = lp.model.objects
        obj = objects[door]
        if obj.sim_model is None or obj.models is None:
            raise ValueError(f"{door} has no sim_model: nothing to simulate")
        if obj.pose.relative_to != "world":
            raise ValueError(f"{door}: the door world needs the hinge posed in 'world'")
        sim = obj.sim_model
        for role, name in (("closed", closed), ("open", open_)):
            if name not in sim.states:
                raise ValueError(f"{door}: its sim_model has no state {name!r} (the "
                                 f"{role} state of the skill's model change); states: "
                                 f"{', '.join(sim.states)}")
        handle = (0.0, 0.0, 0.0)
        if frame is not None:
            model = obj.models[open_]
            fr = model.frames.get(frame) or obj.frames.get(frame)
            if fr is None:
                raise ValueError(f"{door}: static model {open_} has no frame {frame!r}")
            handle = tuple(map(float, fr.xyz))
        hinge = pose_from(obj.pose.xyz, obj.pose.orientation_rpy())
        tip_z = hinge[0][2] + handle[2]
        boxes = []
        for name, o in objects.items():
            if o.articulated or o.movable or o.pose.relative_to != "world":
                continue
            pose = pose_from(o.pose.xyz, o.pose.orientation_rpy())
            for k, shape in enumerate(o.shapes or ([o.shape] if o.shape else [])):
                size = getattr(shape, "box", None)
                if size is None:
                    continue
                pos, quat = compose(pose, pose_from(shape.xyz, shape.rpy))
                reach_z = 0.5 * float((np.abs(quat_to_matrix(quat)) @ np.array(size))[2])
                if abs(pos[2] - tip_z) <= reach_z:
                    boxes.append(Box(f"{name}#{k}" if k else name,
                                     tuple(map(float, pos)), tuple(0.5 * s for s in size),
                                     tuple(map(float, quat))))
        return cls(lp.resolve(sim.urdf), sim.joint, float(sim.states[closed]),
                   float(sim.states[open_]), tuple(map(float, hinge[0])),
                   tuple(map(float, hinge[1])), handle, tuple(boxes))


def slab_geometry(cid: int, body: int, link: int) -> tuple[float, float, float]:
    """(length, half thickness, axis angle) of a door leaf, measured on the URDF at joint 0.

    Why measured: the policy's observation needs the push face and the free end, and
    reading them off the loaded model keeps them in agreement with what collides. The
    body must be at the identity pose; the leaf must be a thin box along one horizontal
    axis of the joint frame.
    """
    lo, hi = (np.array(v) for v in p.getAABB(body, link, physicsClientId=cid))
    ext = hi[:2] - lo[:2]
    long_ax = int(np.argmax(ext))
    short = float(ext[1 - long_ax])
    if short > 0.25 * float(ext[long_ax]):
        raise ValueError("the door leaf is not a thin slab along x or y at joint 0")
    far = hi[long_ax] if abs(hi[long_ax]) >= abs(lo[long_ax]) else lo[long_ax]
    angle = (0.0 if far > 0 else math.pi) if long_ax == 0 else \
        (math.pi / 2 if far > 0 else -math.pi / 2)
    return abs(float(far)), 0.5 * short, angle


def measure_slab(spec: DoorSpec) -> tuple[float, float, float]:
    """:func:`slab_geometry` of a door's URDF, measured in a scratch client (for
    executors that simulate the door in a world of their own)."""
    with quiet():
        cid = p.connect(p.DIRECT)
    try:
        with quiet():
            body = p.loadURDF(str(spec.urdf), useFixedBase=True, physicsClientId=cid)
        joint = next(j for j in range(p.getNumJoints(body, physicsClientId=cid))
                     if p.getJointInfo(body, j, physicsClientId=cid)[1].decode() == spec.joint)
        return slab_geometry(cid, body, joint)
    finally:
        p.disconnect(physicsClientId=cid)


class DoorPhysics:
    """The door, the obstacles and the stand-in tool in a DIRECT client.

    Positions and velocities are planar, in the hinge frame. ``max_force`` (N per axis)
    bounds what the tool can push with.
    """

    def __init__(self, spec: DoorSpec, *, tip_radius: float = 0.02,
                 max_force: float = 40.0) -> None:
        self.spec = spec
        self.tip_radius = tip_radius
        self.max_force = max_force
        with quiet():
            self.client: int = p.connect(p.DIRECT)
        self._hinge = (np.array(spec.hinge_xyz), np.array(spec.hinge_quat))
        self._build()
        #: (length, half thickness, axis angle) of the leaf (:func:`slab_geometry`)
        self.slab = self._measured
        self.max_penetration = 0.0
        self.obstacle_contacts: set[str] = set()

    # -- construction ------------------------------------------------------------------
    def _build(self) -> None:
        cid = self.client
        p.resetSimulation(physicsClientId=cid)
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        p.setTimeStep(1.0 / PHYSICS_HZ, physicsClientId=cid)
        with quiet():
            self.door = p.loadURDF(str(self.spec.urdf), useFixedBase=True, physicsClientId=cid)
        self.joint = self._joint_index(self.spec.joint)
        info = p.getJointInfo(self.door, self.joint, physicsClientId=cid)
        self.limits = (float(info[8]), float(info[9]))
        self._measured = slab_geometry(cid, self.door, self.joint)
        p.resetBasePositionAndOrientation(self.door, *self._hinge, physicsClientId=cid)
        p.setJointMotorControl2(self.door, self.joint, p.VELOCITY_CONTROL, targetVelocity=0.0,
                                force=float(info[7]), physicsClientId=cid)  # joint friction
        self.obstacles: dict[int, str] = {}
        for box in self.spec.obstacles:
            shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=box.half,
                                           physicsClientId=cid)
            body = p.createMultiBody(0.0, shape, -1, box.center, box.quat, physicsClientId=cid)
            self.obstacles[body] = box.name
            for link in range(-1, p.getNumJoints(self.door, physicsClientId=cid)):
                p.setCollisionFilterPair(self.door, body, link, -1, 0, physicsClientId=cid)
        self.pusher = self._make_pusher()

    def _joint_index(self, name: str) -> int:
        for j in range(p.getNumJoints(self.door, physicsClientId=self.client)):
            if p.getJointInfo(self.door, j, physicsClientId=self.client)[1].decode() == name:
                return j
        raise ValueError(f"{self.spec.urdf.name} has no joint {name!r}")

    def _make_pusher(self) -> int:
        """A sphere on an x then y prismatic joint, based at the hinge at handle height."""
        cid = self.client
        sphere = p.createCollisionShape(p.GEOM_SPHERE, radius=self.tip_radius,
                                        physicsClientId=cid)
        base = compose(self._hinge, (np.array([0.0, 0.0, self.spec.handle[2]]),
                                     np.array([0.0, 0.0, 0.0, 1.0])))
        body = p.createMultiBody(
            baseMass=0.0, basePosition=base[0], baseOrientation=base[1],
            linkMasses=[0.5, 0.5], linkCollisionShapeIndices=[-1, sphere],
            linkVisualShapeIndices=[-1, -1], linkPositions=[[0, 0, 0]] * 2,
            linkOrientations=[[0, 0, 0, 1]] * 2, linkInertialFramePositions=[[0, 0, 0]] * 2,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 2, linkParentIndices=[0, 1],
            linkJointTypes=[p.JOINT_PRISMATIC] * 2, linkJointAxis=[[1, 0, 0], [0, 1, 0]],
            physicsClientId=cid)
        p.changeDynamics(body, 1, lateralFriction=0.3, physicsClientId=cid)
        for j in (0, 1):
            p.changeDynamics(body, j, linearDamping=0.0, angularDamping=0.0,
                             physicsClientId=cid)
        return body

    # -- state and commands --------------------------------------------------------------
    def reset(self, theta: float, tip_xy: ArrayLike) -> None:
        """Rebuild the world with the door at rest at ``theta`` and the tool at ``tip_xy``."""
        self._build()
        p.resetJointState(self.door, self.joint, float(theta), 0.0, physicsClientId=self.client)
        tip = np.asarray(tip_xy, dtype=float)
        for j in (0, 1):
            p.resetJointState(self.pusher, j, float(tip[j]), 0.0, physicsClientId=self.client)
        self.set_tip_velocity(np.zeros(2))
        self.max_penetration = 0.0
        self.obstacle_contacts = set()

    def door_state(self) -> tuple[float, float]:
        s = p.getJointState(self.door, self.joint, physicsClientId=self.client)
        return float(s[0]), float(s[1])

    def tip_position(self) -> Array:
        s = p.getJointStates(self.pusher, [0, 1], physicsClientId=self.client)
        return np.array([s[0][0], s[1][0]])

    def set_tip_velocity(self, v: ArrayLike) -> None:
        v = np.asarray(v, dtype=float)
        p.setJointMotorControlArray(self.pusher, [0, 1], p.VELOCITY_CONTROL,
                                    targetVelocities=[float(v[0]), float(v[1])],
                                    forces=[self.max_force] * 2, physicsClientId=self.client)

    def step(self, dt: float) -> None:
        for _ in range(max(1, round(dt * PHYSICS_HZ))):
            p.stepSimulation(physicsClientId=self.client)
            self._watch_obstacles()

    def _watch_obstacles(self) -> None:
        """Record any touch of the tool on fixed geometry (the tool must never do that)."""
        for c in p.getContactPoints(bodyA=self.pusher, physicsClientId=self.client):
            name = self.obstacles.get(c[2])
            if name is not None:
                self.obstacle_contacts.add(name)
                self.max_penetration = max(self.max_penetration, -float(c[8]))

    # -- helpers -----------------------------------------------------------------------
    def tip_world(self) -> Array:
        """The tool tip in the world frame (3D, at handle height), for the executor."""
        tip = self.tip_position()
        local = (np.array([tip[0], tip[1], self.spec.handle[2]]), np.array([0, 0, 0, 1.0]))
        return compose(self._hinge, local)[0]

    def to_hinge(self, xyz: ArrayLike) -> Array:
        """A world point in the hinge frame."""
        return compose(invert(self._hinge), (np.asarray(xyz, dtype=float),
                                             np.array([0, 0, 0, 1.0])))[0]

    def close(self) -> None:
        if self.client >= 0:
            p.disconnect(physicsClientId=self.client)
            self.client = -1

    def __enter__(self) -> DoorPhysics:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
