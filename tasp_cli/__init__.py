"""tasp: Task and Skill Planning for robots with black-box skills.

The package is importable without pulling in any planner or simulator: heavy
dependencies (unified-planning, OMPL, PyBullet, trimesh) are imported lazily by
the modules that need them, so `tasp --version` and `tasp validate` stay fast.
"""

__version__ = "0.1.0"
