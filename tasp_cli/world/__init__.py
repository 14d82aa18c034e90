"""The geometric world: PyBullet scenes built from problems, collision checks, kinematics,
and the physics world simulations run in. The only package that imports PyBullet.

Modules (each with one job; details in their docstrings):

- ``core``: :class:`RobotCore`, the client and robot bookkeeping both worlds share.
- ``scene``: :class:`World`, the PyBullet DIRECT world of one problem (robot, objects,
  static models, attachments); ``objects``, ``robot``, ``geometry``, ``acm``,
  ``filters`` and ``snapshot`` are its parts.
- ``collision``: :class:`CollisionChecker` (``world.checker``): validity hot path,
  contacts, blame.
- ``kinematics``: FK, IK with tolerances and tool frames, base-pose sampling.
- ``physics``: :class:`PhysicsWorld`, the simulation's truth (dynamics, motors, grasps
  as constraints); ``dynamic``, ``sim_objects`` and ``hands`` are its parts.
- ``door``: the CloseDoor door physics; ``solids``: collision shapes as world points.
- ``transforms``: pose math in numpy only.

Nothing here imports PyBullet until a name is used, so ``tasp validate`` stays fast:
the names below resolve lazily.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "World": "scene", "Snapshot": "snapshot",
    "CollisionChecker": "collision", "Contact": "collision", "Blame": "collision",
    "ik": "kinematics", "IKResult": "kinematics", "IKStatus": "kinematics",
    "BaseIKResult": "kinematics", "fk": "kinematics", "tool_pose": "kinematics",
    "sample_base": "kinematics", "base_grid": "kinematics", "region_frame": "kinematics",
    "base_and_arm_ik": "kinematics",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'tasp_cli.world' has no attribute '{name}'")
    return getattr(importlib.import_module(f"tasp_cli.world.{module}"), name)
