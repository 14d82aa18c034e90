"""Motion planning: OMPL for joint groups and the whole body, grid navigation for bases.

Modules (each with one job; the planning algorithms see only callables):

- ``space``: :class:`JointSpace`, configurations as arrays (bounds, wrapping yaw).
- ``planner``: :func:`plan_motion`, one query end to end over callables (guards,
  start/goal checks, OMPL, shortcutting, dense re-validation and repair, timing).
- ``ompl_backend``: the only module that touches OMPL objects; ``seeding``: OMPL's
  global random state, seeded per query.
- ``simplify``, ``timing``: shortcutting with a budget, dense validation; time
  parameterization under velocity (and acceleration) limits.
- ``grid``, ``lattice``, ``navigate``: occupancy grids, the SE2 footprint lattice,
  A* with a definite, blamed "no path"; ``occupancy``: the grid from a world's
  geometry; ``mapfile``: the grid from a ROS map_server map.
- ``bind``: the one place that binds these to a :class:`tasp_cli.world.scene.World`.
- ``envelope``: skill envelopes resolved in a world.
- ``result``: statuses and results (never None).

Importing this package imports neither OMPL nor PyBullet: the names below resolve
lazily, and OMPL is imported on the first plan.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "JointSpace": "space", "plan_motion": "planner", "MotionProblem": "planner",
    "PlannerSettings": "planner", "PlanStatus": "result", "MotionResult": "result",
    "NavResult": "result", "Trajectory": "result", "MotionError": "result",
    "navigate": "navigate", "NavSettings": "navigate", "OccupancyGrid": "grid",
    "footprint_kernels": "grid", "read_ros_map": "mapfile", "time_parameterize": "timing",
    "plan_joints": "bind", "plan_to_pose": "bind", "navigate_base": "bind", "bind": "bind",
    "ik_goals": "bind",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'tasp_cli.motion' has no attribute '{name}'")
    return getattr(importlib.import_module(f"tasp_cli.motion.{module}"), name)
