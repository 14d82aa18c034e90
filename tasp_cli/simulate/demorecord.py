"""``tasp simulate --record-demos``: a demonstration of every skill the run executes.

The recorder reads the physics world's *true* state (not the noisy observation the
robot plans against): what a demonstration should teach is where the skill really
started and how that turned out. It watches the physics steps (and the waypoints of
kinematic moves) while a skill runs to sample the swept tip and held-object poses.
Reading poses never changes the simulation, so a run with and without recording is
the same run.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from tasp_cli.demos.format import Demonstration, FrameRec, ObjectRec, StateRec, SweepRec, TipRec

if TYPE_CHECKING:
    from tasp_cli.world.physics import PhysicsWorld

#: Sweep samples per second of simulated time (a 20 Hz recording, as robot logs go).
SWEEP_HZ = 20.0


def _r(values: Any) -> tuple[float, ...]:
    return tuple(round(float(v), 6) for v in values)


class DemoRecorder:
    """Collects one :class:`Demonstration` per executed skill of one run."""

    def __init__(self, sim: PhysicsWorld, manifest: Any, source: dict[str, Any]) -> None:
        self.sim = sim
        self.m = manifest
        self.source = source
        self.demos: list[Demonstration] = []
        self._open: tuple[Any, StateRec, list[SweepRec]] | None = None
        self._steps = 0
        self._every = 1

    # ------------------------------------------------------------------ snapshots
    def _pose(self, pose: Any) -> dict[str, Any]:
        return {"xyz": _r(pose[0]), "quat": _r(np.asarray(pose[1]) / np.linalg.norm(pose[1]))}

    def _tips(self) -> list[TipRec]:
        out = []
        for g, spec in self.m.robot.groups.items():
            if spec.tip:
                out.append(TipRec(group=g, **self._pose(self.sim.link_pose(spec.tip))))
        return out

    def _object(self, name: str, frames: bool) -> ObjectRec:
        sim = self.sim
        o = sim.objects[name]
        held = sim.holds.get(name)
        recs = [FrameRec(name=f, **self._pose(sim.frame_pose(name, f)))
                for f in sorted(sim.frames(name))] if frames else []
        return ObjectRec(name=name, model=sim.model_of(name) if o.spec.models else None,
                         held_by=held.group if held is not None else None, frames=recs,
                         **self._pose(sim.object_pose(name)))

    def state(self, names: list[str]) -> StateRec:
        base = None
        joints = list(getattr(self.m.robot.base, "joints", None) or [])
        if len(joints) == 3:
            base = _r(self.sim.get_positions(joints))
        objs = [self._object(n, True) for n in names if n in self.sim.objects]
        return StateRec(base=base, tips=self._tips(), objects=objs)

    def _sample(self) -> None:
        self._steps += 1
        if self._open is None or self._steps % self._every:
            return
        self._record()

    def _record(self) -> None:
        """One sweep sample now (every waypoint of a kinematic move: it takes no time,
        so samples share the time of the last physics step)."""
        if self._open is None:
            return
        from tasp_cli.world.physics import DT

        held = [self._object(n, False) for n in sorted(self.sim.holds)
                if n in self.sim.objects]
        self._open[2].append(SweepRec(t=round(self._steps * DT, 4), tips=self._tips(),
                                      held=held))

    # ------------------------------------------------------------------ skill runs
    def started(self, call: Any) -> None:
        """The skill is about to run: its start state, and the sweep watch on."""
        from tasp_cli.world.physics import HZ

        names = list(dict.fromkeys(call.args.values()))
        self._steps, self._every = 0, max(1, round(HZ / SWEEP_HZ))
        self._open = (call, self.state(names), [])
        self.sim.on_step = self._sample
        self.sim.on_pose = self._record

    def ended(self, success: bool, reason: str = "") -> None:
        """The skill's outcome is known (its black box returned and its effects were
        checked): the demonstration is complete."""
        if self._open is None:
            return
        call, start, sweep = self._open
        self.sim.on_step = self.sim.on_pose = None
        self._open = None
        names = list(dict.fromkeys(call.args.values()))
        src = {**self.source, "step": int(call.step.index) + 1}
        self.demos.append(Demonstration(skill=call.skill, args=dict(call.args),
                                        success=success, reason=reason, start=start,
                                        end=self.state(names), sweep=sweep, source=src))
