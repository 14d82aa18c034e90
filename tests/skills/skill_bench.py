"""A simulated robot on a shipped problem's world, posed by hand, with the context a
simulated skill is given (``SimContext``), for the per-class skill tests.

Why not the runner: these tests put the robot and the objects where a situation needs
them (the hand at a handle, an eraser on a cabinet) and call one skill's ``sim:`` entry
point, so that what the skill itself does is what is tested. Everything is real: the
physics world (PyBullet DIRECT), the checking worlds, IK and the executor's
observation.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from tasp_cli.manifest.load import LoadedProblem, load_problem
from tasp_cli.simulate.context import RunState, SimContext
from tasp_cli.simulate.executor import EXACT, PAD_DAMPING, PAD_STIFFNESS, SimExecutor
from tasp_cli.simulate.mirror import unpadded
from tasp_cli.world.physics import PhysicsWorld
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import PoseT, compose, invert, pose_from

ROOT = Path(__file__).resolve().parents[2]
SPOT = ROOT / "problems" / "spot_erase_board.yaml"
BIMANUAL = ROOT / "problems" / "bimanual_peanut_butter.yaml"
BASE = ["base_x", "base_y", "base_yaw"]


class Bench:
    """One run's worlds on ``lp``; close it (or use it as a context manager)."""

    def __init__(self, lp: LoadedProblem, seed: int = 0) -> None:
        self.lp = lp
        self.sim = PhysicsWorld(lp)
        self.mirror = World.from_problem(unpadded(lp))
        self.belief = World.from_problem(lp)
        self.run = RunState(self.sim, self.mirror, self.belief)
        self.rng = np.random.default_rng(seed)
        self.executor = SimExecutor(self.run, EXACT, self.rng, {}, self._file,
                                    lp.manifest.model)

    def __enter__(self) -> Bench:
        return self

    def __exit__(self, *_: Any) -> None:
        for w in (self.sim, self.mirror, self.belief):
            w.close()

    def _file(self, rel: str) -> Path:
        return self.lp.manifest.base_dir / rel

    # ------------------------------------------------------------ posing
    def base(self, x: float, y: float, yaw: float) -> None:
        self.sim.set_positions(BASE, [x, y, yaw])

    def arm(self, q: Any, group: str = "arm") -> None:
        self.sim.set_positions(self.sim.group_joints(group), q)

    def reach(self, pose: PoseT, group: str = "arm",
              tool: tuple[str, str] | None = None) -> np.ndarray:
        """Put the arm where its tip (or ``tool``'s frame) is at ``pose``; the joints."""
        q = self.context("reach", group=group).ik(group, pose, tool=tool, tol_xyz=0.002,
                                                  tol_rpy=0.02)
        assert q is not None, f"no IK solution for {pose}"
        self.arm(q, group)
        return q

    def frame(self, name: str, frame: str, rpy: tuple[float, float, float] = (0, 0, 0)
              ) -> PoseT:
        """A frame of an object, turned by ``rpy``, in the world."""
        return compose(self.sim.frame_pose(name, frame), pose_from([0, 0, 0], list(rpy)))

    def felt(self, names: list[str]) -> None:
        """The compliant pad a force-controlled tool meets its surface through (as the
        executor sets it before a force_control skill)."""
        for n in names:
            if n not in self.sim.holds:
                self.sim.set_compliance(n, PAD_STIFFNESS, PAD_DAMPING)

    # ------------------------------------------------------------ the skill's view
    def context(self, skill: str, *, args: dict[str, str] | None = None,
                params: dict[str, Any] | None = None, group: str | None = "arm",
                tool: tuple[str, str] | None = None,
                changes: list[dict[str, Any]] | None = None,
                segment: tuple[list[str], np.ndarray] | None = None,
                termination: PoseT | None = None,
                initiation: tuple[PoseT, float, float] | None = None,
                termination_tol: tuple[float, float] | None = None) -> SimContext:
        """What the skill sees now: the step's objects (``args`` bound to objects, not
        places) may be touched."""
        args = args or {}
        obs = self.executor.observe()
        return SimContext(self.run, skill=skill, args=args, params=params or {},
                          group=group, tool=tool, changes=changes or [], segment=segment,
                          rng=self.rng, obs=obs,
                          named=frozenset(v for v in args.values() if v in self.lp.model.objects),
                          files=self._file, termination=termination, initiation=initiation,
                          termination_tol=termination_tol)

    def skill_params(self, skill: str) -> dict[str, Any]:
        impl = self.lp.manifest.model.skills[skill].implementation
        return dict(impl.params or {})


def spot() -> Bench:
    return Bench(load_problem(SPOT))


def bimanual() -> Bench:
    return Bench(load_problem(BIMANUAL))


def hold(bench: Bench, obj: str, grasp: PoseT, group: str = "arm") -> None:
    """``obj`` in the hand at ``grasp`` (the object's frame to the tip), held."""
    tip = bench.sim.link_pose(bench.sim.tip_link(group))
    bench.sim.set_object_pose(obj, compose(tip, invert(grasp)))
    bench.context("hold").attach(obj, group)
