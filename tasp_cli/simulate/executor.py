"""The Executor protocol: what the plan says, apart from the robot it runs on.

The runner (runner.py) reads a bundle and decides *what* to do: which motion next,
re-planned or not, which skill with which arguments, what to check. An
:class:`Executor` is *the robot*: it observes, follows joint trajectories, opens a
gripper, runs a skill's black box and answers attribute classifiers. ``SimExecutor``
is the simulated robot; docs/execution.md shows one for a real robot.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from tasp_cli.bundle.format import Step
from tasp_cli.simulate.context import RunState, SimContext
from tasp_cli.simulate.mirror import sync
from tasp_cli.simulate.observation import Observation, observe
from tasp_cli.simulate.settings import Perturbation
from tasp_cli.simulate.targets import Goal, Path
from tasp_cli.skills.boundary import guarded
from tasp_cli.skills.protocol import Motion, SkillOutcome, Status

EXACT = Perturbation()

#: Contact model of a force-controlled tool on its surface: N/m per contact point, N s/m.
PAD_STIFFNESS, PAD_DAMPING = 1000.0, 40.0


@dataclass
class SkillCall:
    """One skill invocation as the runner resolved it."""

    step: Step
    skill: str
    entry: str | None                      # implementation.sim
    args: dict[str, str]                   # parameter -> object
    params: dict[str, Any]
    group: str | None
    tool: tuple[str, str] | None
    changes: list[dict[str, Any]]
    named: frozenset[str]
    segment: Path | None = None            # the (re-planned) skill/navigate motion
    goals: list[Goal] = field(default_factory=list)
    termination: Any = None                # where the envelope says the tool ends
    initiation: Any = None                 # (pose, tol_xyz, tol_rpy): where it may start
    termination_tol: Any = None            # (tol_xyz, tol_rpy) around ``termination``
    observation: Observation | None = None  # what the step was planned against
    head: list[Any] = field(default_factory=list)   # the head motions followed
    trajectory: str | None = None          # the manifest's implementation.trajectory


class Executor(Protocol):
    """A robot that runs plan steps. Poses are (position, quaternion xyzw) pairs."""

    def observe(self) -> Observation:
        """Joint values, object poses, static-model states and grasps, as perceived."""
        ...

    def follow(self, path: Path, call: SkillCall) -> Motion:
        """Execute a joint trajectory (head, tail, navigation); stop and say why if it
        cannot (a collision, a fault)."""
        ...

    def open_gripper(self, group: str, call: SkillCall) -> Motion:
        """Open a hand before a grasp's final approach."""
        ...

    def run_skill(self, call: SkillCall) -> SkillOutcome:
        """Run the step's black box to completion."""
        ...

    def classify(self, predicate: str, entry: str, args: list[str]) -> bool:
        """Decide an attribute-classifier predicate (dirty(b1)) now."""
        ...

    def resting(self, obj: str, on: str) -> bool:
        """Does the object rest on that support (after a placement)?"""
        ...

    def keyframe(self, label: str, step: Any = None, outcome: str | None = None) -> None:
        """Optionally record a picture of the step (its bundle Step, and after it its
        outcome); may do nothing."""
        ...


class WorldView:
    """What a classifier may read: coverage, run memory, models, grasps, skill params."""

    def __init__(self, run: RunState, manifest: Any, predicate: str = "") -> None:
        self._run, self._manifest = run, manifest
        self.state = run.memory
        #: the predicate being decided, as the manifest names it (a classifier reads its
        #: skill's params through it, so it need not know the name)
        self.predicate = predicate

    def coverage(self, surface: str) -> float:
        return self._run.coverage.fraction(surface)

    def model_of(self, name: str) -> str:
        return self._run.sim.model_of(name)

    def held(self) -> dict[str, str]:
        return self._run.sim.held()

    def param(self, predicate: str, name: str, default: Any) -> Any:
        """``name`` from the params of the skills whose effects mention ``predicate``."""
        for skill in self._manifest.skills.values():
            mentions = any(e.predicate == predicate for e in skill.effects)
            if mentions and name in skill.implementation.params:
                return skill.implementation.params[name]
        return default


class SimExecutor:
    """The simulated robot: physics truth, mirror checks, belief for IK (context.py)."""

    def __init__(self, run: RunState, perturbation: Perturbation, rng: np.random.Generator,
                 loaded: dict[str, Callable[..., Any]], files: Callable[[str], Any],
                 manifest: Any, recorder: Any | None = None) -> None:
        self.run = run
        self.pert = perturbation
        self.rng = rng
        self.loaded = loaded
        self.files = files
        self.manifest = manifest
        self.recorder = recorder
        self._obs: Observation | None = None

    def observe(self) -> Observation:
        """What the robot perceives; the mirror, which checks motions against the truth,
        is brought up to date with the exact state at the same time."""
        sync(self.run.mirror, observe(self.run.sim, EXACT, self.rng))
        self._obs = observe(self.run.sim, self.pert, self.rng)
        return self._obs

    def context(self, call: SkillCall) -> SimContext:
        obs = call.observation or self._obs or self.observe()
        seg = (call.segment.joints, call.segment.points) if call.segment is not None else None
        return SimContext(self.run, skill=call.skill, args=call.args, params=call.params,
                          group=call.group, tool=call.tool, changes=call.changes, segment=seg,
                          rng=self.rng, obs=obs, named=call.named, files=self.files,
                          termination=call.termination, trajectory=call.trajectory,
                          initiation=call.initiation, termination_tol=call.termination_tol)

    def follow(self, path: Path, call: SkillCall) -> Motion:
        return self.context(call).move(path.joints, path.points)

    def open_gripper(self, group: str, call: SkillCall) -> Motion:
        self.context(call).gripper(group, close=False)
        return Motion(True)

    def run_skill(self, call: SkillCall) -> SkillOutcome:
        if call.entry is None:
            return SkillOutcome.failure("the step names no simulated implementation")
        fn = self.loaded[call.entry]
        if call.step.implementation.class_ == "force_control":
            # a force-controlled tool meets its surface through a compliant pad (felt)
            for name in call.named:
                if name not in self.run.sim.holds and name in self.run.sim.objects:
                    self.run.sim.set_compliance(name, PAD_STIFFNESS, PAD_DAMPING)
        ctx = self.context(call)
        # a black box that raises anything (SystemExit too) is a failed step: SkillCrash,
        # reported with its traceback by the runner
        return guarded(call.entry, lambda: as_outcome(fn(ctx)))

    def classify(self, predicate: str, entry: str, args: list[str]) -> bool:
        view = WorldView(self.run, self.manifest, predicate)
        return guarded(entry, lambda: bool(self.loaded[entry](view, *args)))

    def resting(self, obj: str, on: str) -> bool:
        sim = self.run.sim
        if obj in sim.holds or sim.speed(obj) > 0.01:
            return False
        return bool(sim.contact_points(obj, on, 0.003))

    def keyframe(self, label: str, step: Any = None, outcome: str | None = None) -> None:
        if self.recorder is not None:
            self.recorder.frame(self.run.sim, label, step, outcome)


def as_outcome(result: Any) -> SkillOutcome:
    """A skill's return value as a SkillOutcome (duck-typed: plugins may return their
    own result objects with ``success``/``ok``, ``message`` and ``info``/``data``)."""
    if isinstance(result, SkillOutcome):
        return result
    if isinstance(result, bool):
        return SkillOutcome(Status.SUCCESS if result else Status.EXECUTION_FAILURE)
    ok = getattr(result, "success", getattr(result, "ok", None))
    if ok is None:
        return SkillOutcome.failure(f"the skill returned {type(result).__name__}, not an outcome")
    msg = str(getattr(result, "message", ""))
    data = getattr(result, "data", None) or getattr(result, "info", None) or {}
    small = {k: v for k, v in dict(data).items() if isinstance(v, (int, float, str, bool))}
    return SkillOutcome(Status.SUCCESS if ok else Status.EXECUTION_FAILURE, msg, small)
