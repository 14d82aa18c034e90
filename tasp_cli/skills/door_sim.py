"""The CloseDoor policy's door world: :class:`DoorEnv`, the start-state sampler.

The physics (the door's URDF, the obstacles, the stand-in tool on force-limited
motors) is :class:`tasp_cli.world.door.DoorPhysics`; this adds what the policy sees
and obeys: its :class:`~tasp_cli.skills.learned_policy.DoorGeometry` and a speed limit
on every command, so no caller can move the tool faster than an arm would.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.skills.learned_policy import Array, DoorGeometry, clip_speed
from tasp_cli.world.door import PHYSICS_HZ, Box, DoorPhysics, DoorSpec, measure_slab

__all__ = ["PHYSICS_HZ", "Box", "DoorEnv", "DoorSpec", "door_geometry", "sample_start"]


def door_geometry(spec: DoorSpec, tip_radius: float = 0.02) -> DoorGeometry:
    """The policy's :class:`DoorGeometry` for a door, measured in a scratch client.

    For executors that simulate the door in a world of their own and need the geometry
    to build observations (:func:`~tasp_cli.skills.learned_policy.close_door_observation`).
    """
    length, half, angle = measure_slab(spec)
    return DoorGeometry(length, half, angle, spec.closed, spec.open, tip_radius=tip_radius)


class DoorEnv(DoorPhysics):
    """The door world: implements :class:`~tasp_cli.skills.learned_policy.DoorEnvLike`.

    ``max_speed`` (m/s) clips every tool command.
    """

    def __init__(self, spec: DoorSpec, *, tip_radius: float = 0.02, max_force: float = 40.0,
                 max_speed: float = 0.3) -> None:
        self.max_speed = max_speed
        super().__init__(spec, tip_radius=tip_radius, max_force=max_force)
        length, half, angle = self.slab
        self.geometry = DoorGeometry(length, half, angle, spec.closed, spec.open,
                                     tip_radius=tip_radius)

    def set_tip_velocity(self, v: ArrayLike) -> None:
        super().set_tip_velocity(clip_speed(v, self.max_speed))

    def __enter__(self) -> DoorEnv:
        return self


def sample_start(env: DoorEnv, rng: np.random.Generator, *, side: str = "handle",
                 door_noise: float = 0.05, along: float = 0.02,
                 normal: float = 0.015) -> tuple[float, Array]:
    """A start state: the door near ``open`` and the tool near the initiation frame.

    The door angle is uniform within ``door_noise`` of ``open``, cut at the joint limit.
    The tool starts at the ``open`` model's handle frame carried by the actual door
    angle (the head motion aims at the handle it sees), then moved by up to ``along``
    along the slab and ``normal`` off it; ``normal`` stays below the handle's clearance
    so the tool never starts inside the slab. ``side='push'`` mirrors the handle onto
    the push face (the initiation pose that makes the skill easier, kept for training).
    """
    g = env.geometry
    lo, hi = env.limits
    theta = float(rng.uniform(max(lo, g.open - door_noise), min(hi, g.open + door_noise)))
    u, n = g.to_slab(g.open, env.spec.handle)
    if side == "push":
        n = abs(n)
    elif side != "handle":
        raise ValueError(f"side must be 'handle' or 'push', not {side!r}")
    clearance = abs(n) - g.half_thickness - g.tip_radius
    if normal >= clearance:
        raise ValueError(f"normal noise {normal} m would start the tool inside the slab")
    du, dn = rng.uniform(-along, along), rng.uniform(-normal, normal)
    return theta, g.from_slab(theta, u + du, n + dn)
