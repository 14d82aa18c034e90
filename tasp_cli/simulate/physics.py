"""The physics world's old address: it lives in ``tasp_cli.world.physics`` (world/ is the
only package that talks to PyBullet). Kept only for ``simulate/record.py``, whose import
moves there with its next change; import from ``tasp_cli.world.physics`` elsewhere."""

from tasp_cli.world.physics import DT, HZ, PhysicsWorld

__all__ = ["DT", "HZ", "PhysicsWorld"]
