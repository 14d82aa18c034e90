"""The ``builtin`` skill class: a vendor's routine, called as an opaque callable.

:func:`open_door` is what an integrator writes around a vendor's built-in behaviour:
build the routine, hand it the robot, report its outcome. The routine itself
(:class:`VendorDoorOpener`) stands in for closed code; the planner knows only its
envelope. It does what mobile manipulators' door routines do: close the hand on the
handle, swing the door along its arc with the whole body following (the arm reaches,
the base walks through the doorway as the handle moves away), let go when the door
is open, and report. The door moves only because the hand pulls and pushes it: its
joint is simulated, never set.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tasp_cli.skills.protocol import SkillContext, SkillOutcome, model_change
from tasp_cli.world.transforms import as_pose, compose, invert, yaw_quat


@dataclass(frozen=True)
class VendorDoorOpener:
    """Open a hinged door by its handle, from its ``closed`` static model to its ``open``
    one (the models' names, as the skill's model change gives them). ``speed`` is the
    door's angular speed (rad/s) the routine aims for; ``tol`` how close to the open
    state counts as open (rad)."""

    door: str
    closed: str
    open: str
    speed: float = 0.4
    tol: float = 0.03
    increment: float = 0.02

    def run(self, robot: Any) -> SkillOutcome:
        env = robot.door_env(self.door, closed=self.closed, open_=self.open)
        g = env.geometry
        theta, _ = env.door_state()
        if not robot.grip(robot.group, self.door):
            return SkillOutcome.failure(f"the hand is not at a handle of {self.door}")
        servo = robot.servo()
        hinge = robot.object_pose(self.door)
        start = servo.tip_pose()
        theta0 = theta
        total = g.open - theta0
        n = max(1, math.ceil(abs(total) / self.increment))
        for k in range(1, n + 1):
            turn = total * k / n
            target = _swing(start, hinge, turn)
            m = servo.goto(target[0], target[1], self.increment / self.speed, tol=0.02)
            if not m.ok:
                robot.ungrip(robot.group)
                now, _ = env.door_state()
                return SkillOutcome.failure(f"the routine stopped at door angle {now:.2f}: "
                                            f"{m.message}", door_angle=round(now, 3))
        robot.ungrip(robot.group)
        robot.step(48)
        theta, _ = env.door_state()
        data = {"door_angle": round(theta, 3)}
        if abs(theta - g.open) > self.tol:
            return SkillOutcome.failure(f"{self.door} stopped at {theta:.2f} rad, open is "
                                        f"{g.open:.2f}", **data)
        return SkillOutcome.success(f"{self.door} opened to {theta:.2f} rad", **data)


def _swing(pose: Any, hinge: Any, angle: float) -> Any:
    """A pose turned by ``angle`` about the hinge's vertical axis."""
    turn = (np.zeros(3), yaw_quat(angle))
    about = as_pose(hinge[0])
    return compose(compose(about, turn), compose(invert(about), pose))


def open_door(ctx: SkillContext) -> SkillOutcome:
    """The manifest's ``sim:`` entry point for OpenDoor: run the vendor routine on the
    object of the skill's model change, from its ``from`` model to its ``to`` model."""
    try:
        change = model_change(ctx, ctx.skill)
    except ValueError as exc:
        return SkillOutcome.failure(str(exc))
    routine = VendorDoorOpener(change["object"], change["from"], change["to"],
                               **{k: float(v) for k, v in ctx.params.items()
                                  if k in ("speed", "tol")})
    return routine.run(ctx)


@dataclass(frozen=True)
class StationRoutine:
    """A station's own routine (a sink's tap, a stove's burner): it works on whatever
    rests on the station, and the arm takes no part. It runs for ``duration`` seconds of
    simulated time and leaves a mark in the run memory (``state["treated"][mark]``) only
    if the object rests on the station, free of the hand, the whole time; the attribute
    classifiers (``tasp_cli.skills.classifiers:treated_clean``, ``:treated_cook``) read
    that mark, so a plan that treats food it is still holding, or food that fell off,
    fails its postcondition."""

    obj: str
    station: str
    mark: str
    duration: float = 1.0

    def run(self, robot: Any) -> SkillOutcome:
        steps = max(1, round(self.duration * 240))
        for k in range(0, steps, 24):
            if not robot.in_contact(self.obj, self.station, 0.003):
                return SkillOutcome.failure(f"{self.obj} does not rest on {self.station}")
            if robot.group is not None and robot.hand_contacts(robot.group, self.obj):
                return SkillOutcome.failure(f"{self.obj} is still in the hand")
            robot.step(min(24, steps - k))
        robot.state.setdefault("treated", {}).setdefault(self.mark, [])
        if self.obj not in robot.state["treated"][self.mark]:
            robot.state["treated"][self.mark].append(self.obj)
        return SkillOutcome.success(f"{self.obj} treated ({self.mark}) on {self.station}")


def treat(ctx: SkillContext) -> SkillOutcome:
    """The ``sim:`` entry point of a station skill (Clean at a sink, Cook at a stove).
    ``params``: ``object`` and ``station`` name the skill's parameters for the object and
    the station, ``mark`` the attribute it gives, ``duration`` (s, default 1)."""
    obj = ctx.args.get(str(ctx.params.get("object", "obj")))
    station = ctx.args.get(str(ctx.params.get("station", "station")))
    mark = ctx.params.get("mark")
    if obj is None or station is None or not mark:
        return SkillOutcome.failure("treat needs params 'object' and 'station' naming the "
                                    "skill's parameters, and a 'mark'")
    duration = float(ctx.params.get("duration", 1.0))
    return StationRoutine(obj, station, str(mark), duration).run(ctx)
