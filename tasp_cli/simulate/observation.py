"""What the executor perceives, and the execution-time uncertainty of ``--perturb``.

An :class:`Observation` is plain data: robot joints, object poses, static-model states
and what each hand holds (with the in-hand pose). The runner keeps its kinematic
worlds in step with observations (mirror.py), never with the physics directly, so a
real robot's executor only has to produce the same data.

Which objects are perturbed (documented in docs/execution.md): every movable object,
and every support (an object with a ``surface``) posed in the world frame, i.e.
furniture that may stand a little elsewhere than the map says. Walls, floors, doors
and wall-mounted boards are where the map says. Objects resting relative to a
perturbed support move with it, then get their own displacement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from tasp_cli.simulate.settings import Perturbation
from tasp_cli.world.transforms import PoseT, compose, invert, quat_mul, yaw_quat

if TYPE_CHECKING:
    from tasp_cli.world.physics import PhysicsWorld


@dataclass
class Observation:
    joints: dict[str, float]
    poses: dict[str, PoseT]                      # objects nothing holds
    models: dict[str, str]                       # articulated objects: (nearest) state
    held: dict[str, tuple[str, PoseT]] = field(default_factory=dict)  # obj -> (group, local)
    joint_values: dict[str, float] = field(default_factory=dict)      # sim-model joints


def perturbed_objects(lp: Any) -> list[str]:
    """Movable objects and free-standing supports, parents before children."""
    objs = lp.model.objects
    held = set(lp.model.robot.holding)
    chosen = [n for n, o in objs.items() if n not in held and (
        o.movable or (o.surface is not None and o.pose.relative_to == "world"))]

    def depth(n: str) -> int:
        d, cur = 0, objs[n].pose.relative_to
        while cur != "world" and d < 64:
            d, cur = d + 1, objs[cur].pose.relative_to
        return d

    return sorted(chosen, key=lambda n: (depth(n), list(objs).index(n)))


def _jitter(pose: PoseT, rng: np.random.Generator, sigma: float, yaw_sigma: float) -> PoseT:
    d = rng.normal(0.0, 1.0, size=3)
    pos = pose[0] + np.array([d[0] * sigma, d[1] * sigma, 0.0])
    quat = quat_mul(yaw_quat(float(d[2] * yaw_sigma)), pose[1])
    return pos, quat / np.linalg.norm(quat)


def displace(world: PhysicsWorld, pert: Perturbation, rng: np.random.Generator
             ) -> dict[str, list[float]]:
    """Move the perturbed objects in the physics world; returns the displacements."""
    out: dict[str, list[float]] = {}
    if pert.sigma <= 0 and pert.yaw_sigma <= 0:
        return out
    for name in perturbed_objects(world.problem):
        before = world.object_pose(name)
        after = _jitter(before, rng, pert.sigma, pert.yaw_sigma)
        world.set_object_pose(name, after)
        out[name] = [round(float(v), 5) for v in (*(after[0] - before[0])[:2],
                                                  _yaw(after[1]) - _yaw(before[1]))]
    return out


def _yaw(q: np.ndarray) -> float:
    x, y, z, w = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def observe(world: PhysicsWorld, pert: Perturbation, rng: np.random.Generator) -> Observation:
    """The physics world as the robot perceives it: exact joints and known fixed
    geometry, noisy poses of the objects that can be elsewhere than planned."""
    noisy = set(perturbed_objects(world.problem)) if pert.obs_sigma > 0 else set()
    joints = dict(zip(world.rb.movable_names,
                      world.get_positions(world.rb.movable_names).tolist(), strict=True))
    poses: dict[str, PoseT] = {}
    models: dict[str, str] = {}
    values: dict[str, float] = {}
    for name, o in world.objects.items():
        if o.spec.models is not None:
            models[name] = world.model_of(name)
        if o.mode == "articulated":
            values[name] = world.joint_state(name)[0]
        if name in world.holds:
            continue
        pose = world.object_pose(name)
        if name in noisy:
            pose = _jitter(pose, rng, pert.obs_sigma, pert.obs_yaw_sigma)
        poses[name] = pose
    held: dict[str, tuple[str, PoseT]] = {}
    for name, h in world.holds.items():
        if name not in world.objects:
            continue
        local = world.grasp_local(name)
        if name in noisy:
            tip = world.link_frame(h.tip)
            seen = _jitter(compose(tip, local), rng, pert.obs_sigma, pert.obs_yaw_sigma)
            local = compose(invert(tip), seen)
        held[name] = (h.group, local)
    return Observation(joints, poses, models, held, values)

