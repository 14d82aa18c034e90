"""``tasp simulate`` as one library call: read the bundle, vet its code, run it.

Order matters for safety: the bundle is read and verified (hashes, safe paths) and
every ``module:callable`` it names is vetted against the trust rule
(``tasp_cli.skills.registry``) before anything is imported, so a corrupt bundle or
untrusted code is an exit-2 error that runs nothing.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable
from pathlib import PurePosixPath
from typing import Any

import numpy as np

from tasp_cli.bundle.reader import Bundle, read_bundle
from tasp_cli.errors import Diagnostic, InputError, Location
from tasp_cli.motion.seeding import derive_seed
from tasp_cli.simulate.report import RunReport
from tasp_cli.simulate.settings import SimulateRequest
from tasp_cli.skills import registry

Progress = Callable[[str], None]


def _err(b: Bundle, rel: str, code: str, msg: str) -> InputError:
    return InputError([Diagnostic(Location(str(b.root / rel)), code, msg)])


def load_inputs(b: Bundle) -> Any:
    """The problem (and its manifest) from the bundle's own copy of the inputs."""
    from tasp_cli.manifest.references import load_confined

    lp, refs = load_confined(b.path(b.input_path("problem")), b.root,
                             [st.implementation.params for st in b.plan.steps])
    b.check_references(refs)
    skills = lp.manifest.model.skills
    for st in b.plan.steps:
        if st.skill not in skills:
            raise _err(b, "plan.json", "bundle-corrupt", f"step {st.index + 1} runs skill "
                       f"'{st.skill}', which the bundle's manifest does not define")
        if not st.segments:
            raise _err(b, "plan.json", "bundle-incomplete", f"step {st.index + 1} "
                       f"({st.skill}) has no segments")
        for seg in st.segments:
            if any(len(pt.positions) != len(seg.joint_names) for pt in seg.points):
                raise _err(b, "plan.json", "bundle-corrupt", f"step {st.index + 1} "
                           f"({st.skill}): a {seg.kind} waypoint does not match its joints")
    return lp


def code_refs(b: Bundle, lp: Any) -> list[registry.CodeRef]:
    """Every module:callable the run may import, with where the bundle names it."""
    m = lp.manifest.model
    refs: list[registry.CodeRef] = []
    where_plan = str(b.root / "plan.json")
    for st in b.plan.steps:
        if st.implementation.sim is None:
            raise _err(b, "plan.json", "bundle-incomplete", f"step {st.index + 1} "
                       f"({st.skill}) names no simulated implementation (implementation.sim)")
        refs.append(registry.CodeRef(st.implementation.sim,
                                     f"{where_plan} (step {st.index + 1}, {st.skill})"))
    for name in m.predicates:
        pred = m.predicate(name)
        if pred is not None and pred.kind == "classifier" and pred.classifier:
            refs.append(registry.CodeRef(pred.classifier,
                                         f"{lp.manifest.path} (predicate {name})"))
    seen: dict[str, registry.CodeRef] = {}
    for r in refs:
        seen.setdefault(r.target, r)
    return list(seen.values())


def simulate(req: SimulateRequest, progress: Progress | None = None) -> RunReport:
    """Run a bundle in simulation; the report says how every step went."""
    t0 = time.perf_counter()
    if req.record is not None:   # before any work: the recording may not replace files
        from tasp_cli.bundle.target import check_record_folder

        check_record_folder(req.record)
    if req.record_demos is not None:   # a wrong suffix is said before the run, not after
        from tasp_cli.demos.io import check_demo_path

        check_demo_path(req.record_demos)
    b = read_bundle(req.bundle, verify=req.verify)
    lp = load_inputs(b)
    skills = lp.manifest.model.skills
    for name in sorted(req.explore_skills - set(skills)):
        from tasp_cli.manifest.messages import declared

        raise _err(b, "plan.json", "unknown-name", f"--explore-skill {name}: the bundle's "
                   f"manifest has no such skill{declared(name, skills)}")
    refs = code_refs(b, lp)
    untrusted = registry.check_trust(refs, trust=req.trust)
    if untrusted and progress:
        for r in untrusted:
            progress(f"warning: running untrusted code {r.target} ({r.where}) [--trust]")
    loaded = {r.target: registry.load(r.target, r.where) for r in refs}
    report = RunReport(problem=b.plan.problem, bundle=str(req.bundle), seed=req.seed,
                       perturb=req.perturbation.sigma,
                       untrusted=[r.target for r in untrusted])
    with contextlib.ExitStack() as stack:
        _execute(b, lp, req, loaded, report, stack, progress)
    report.wall_s = time.perf_counter() - t0
    return report


#: The belief's extra padding of movable objects, in observation-noise sigmas.
BELIEF_MARGIN = 2.0


def _execute(b: Bundle, lp: Any, req: SimulateRequest, loaded: dict[str, Any],
             report: RunReport, stack: contextlib.ExitStack, progress: Progress | None) -> None:
    from tasp_cli.simulate.adjust import Adjuster
    from tasp_cli.simulate.checks import check_classifiers
    from tasp_cli.simulate.executor import SimExecutor
    from tasp_cli.simulate.observation import displace
    from tasp_cli.simulate.runner import Runner

    run, replay = _worlds(lp, req, stack)
    report.displaced = displace(run.sim, req.perturbation,
                                np.random.default_rng(derive_seed(req.seed, "displace")))
    recorder = None
    if req.record is not None:
        from tasp_cli.simulate.record import Recorder

        recorder = Recorder(req.record, req.record_size)
    manifest_dir = PurePosixPath(next(i.path for i in b.info.inputs
                                      if i.role == "manifest")).parent

    def files(rel: str) -> Any:
        return b.path(str(manifest_dir / rel))

    demos, explore = _demos(b, lp, req, run.sim), _exploration(req)
    executor = SimExecutor(run, req.perturbation,
                           np.random.default_rng(derive_seed(req.seed, "observe")), loaded,
                           files, lp.manifest.model, recorder)
    runner = Runner(b.plan.steps, lp.manifest.model, executor, run.belief, replay,
                    Adjuster(run.belief, req.seed, plan_world=replay.world),
                    lambda: run.sim_time, progress, demos=demos, explore=explore)
    runner.run(report)
    if demos is not None and req.record_demos is not None:
        from tasp_cli.demos.io import write_demos

        report.demos = len(demos.demos)
        write_demos(req.record_demos, demos.demos, append=True)
    if report.failed is None:
        goal, _ = check_classifiers(executor, lp.manifest.model, lp.model.goal, {})
        report.goal.update(goal)
    if recorder is not None:
        report.records = recorder.write()


def _worlds(lp: Any, req: SimulateRequest, stack: contextlib.ExitStack) -> tuple[Any, Any]:
    """The physics (the truth), the mirror (the truth without padding, for checking
    motions), the belief and the plan's own replay, closed with ``stack``."""
    from tasp_cli.simulate.context import RunState
    from tasp_cli.simulate.mirror import unpadded
    from tasp_cli.simulate.replay import PlanReplay
    from tasp_cli.world.physics import PhysicsWorld
    from tasp_cli.world.scene import World

    sim = stack.enter_context(PhysicsWorld(lp))
    mirror = stack.enter_context(World.from_problem(unpadded(lp)))
    # the belief plans with the manifest's padding, the margin refinement planned with,
    # and keeps room for its own observation noise around the movable objects it sees
    belief = stack.enter_context(World.from_problem(lp))
    margin = BELIEF_MARGIN * req.perturbation.obs_sigma
    if margin > 0:
        belief.checker.keep_clear([n for n, o in lp.model.objects.items() if o.movable],
                                  margin)
    replay = PlanReplay(lp)
    stack.callback(replay.close)
    return RunState(sim, mirror, belief), replay


def _demos(b: Bundle, lp: Any, req: SimulateRequest, sim: Any) -> Any:
    """The demonstration recorder of ``--record-demos``, or None."""
    if req.record_demos is None:
        return None
    from tasp_cli.simulate.demorecord import DemoRecorder

    return DemoRecorder(sim, lp.manifest.model, {
        "problem": b.plan.problem, "seed": req.seed, "perturb": req.perturbation.sigma,
        "explore": req.explore})


def _exploration(req: SimulateRequest) -> Any:
    """The initiation offsets of ``--explore``, or None."""
    if req.explore <= 0:
        return None
    from tasp_cli.simulate.explore import Exploration

    return Exploration(req.explore, np.random.default_rng(derive_seed(req.seed, "explore")),
                       req.explore_skills)
