"""Turn a refined plan into a bundle: plan.json, PDDL, learned facts, copies of inputs.

Why rounding: plan.json must be byte-identical for the same inputs and seed, and it is
read by people and exporters; positions, velocities, accelerations and times are
rounded to 1e-6 (a micrometre, a microradian, a microsecond), far below any robot's
repeatability, so the file is compact and stable.

Why shift continuous joints: a planar base's yaw is continuous and each motion is
unwrapped from where it starts, so two segments may meet at angles 2 pi apart; every
segment is shifted by whole turns to start where the one before it (in the whole
plan) ended, so consumers see one continuous angle.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from tasp_cli import __version__
from tasp_cli.bundle.format import (
    BundleInfo,
    Implementation,
    InputFile,
    Plan,
    SceneEvent,
    Segment,
    Step,
    Target,
    TrajectoryPoint,
)
from tasp_cli.bundle.writer import canonical_json, sha256, write_bundle
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.manifest.references import input_files
from tasp_cli.refine.atam import Outcome
from tasp_cli.refine.result import SegmentOut
from tasp_cli.refine.settings import RefineSettings

DIGITS = 6
TWO_PI = 2.0 * math.pi


def _r(x: float) -> float:
    v = round(float(x), DIGITS)
    return 0.0 if v == 0 else v


def _segment(s: SegmentOut, last: dict[str, float], continuous: set[str]) -> Segment:
    """A refined segment as bundle data, continuous joints continuing from ``last``."""
    q = np.array(s.positions, dtype=float)
    for k, name in enumerate(s.joint_names):
        if name in continuous and name in last and len(q):
            q[:, k] += TWO_PI * round((last[name] - q[0, k]) / TWO_PI)
    n = len(s.joint_names)
    vel = s.velocities if s.velocities is not None else np.zeros((len(q), n))
    acc = s.accelerations if s.accelerations is not None else np.zeros((len(q), n))
    if len(q):
        last.update(zip(s.joint_names, q[-1].tolist(), strict=True))
    return Segment(kind=s.kind, joint_names=list(s.joint_names), points=[
        TrajectoryPoint(positions=[_r(x) for x in row], velocities=[_r(x) for x in dv],
                        accelerations=[_r(x) for x in da], time_from_start=_r(t))
        for row, dv, da, t in zip(q, vel, acc, s.times, strict=True)])


def continuous_joints(lp: LoadedProblem) -> set[str]:
    """The robot's joints its URDF declares continuous."""
    from tasp_cli.manifest.urdf import read_urdf

    info = read_urdf(lp.manifest.resolve(lp.manifest.model.robot.urdf))
    return {n for n, j in info.joints.items() if j.type == "continuous"}


def build_plan(lp: LoadedProblem, outcome: Outcome, seed: int) -> Plan:
    skills = lp.manifest.model.skills
    steps = []
    continuous, last = continuous_joints(lp), {}
    for i, (ps, ref) in enumerate(zip(outcome.plan, outcome.refinements, strict=True)):
        impl = skills[ps.skill].implementation
        segs = [_segment(s, last, continuous) for s in ref.segments]
        events = [SceneEvent(after=e.after, kind=e.kind, object=e.object, group=e.group,
                             state=e.state,
                             pose_xyz=tuple(_r(v) for v in e.pose[0]) if e.pose else None,
                             pose_quat=tuple(_r(v) for v in e.pose[1]) if e.pose else None)
                  for e in ref.events]
        targets = [Target(kind=t.kind, group=t.group, relative_to=t.relative_to,
                          frame=t.frame, tool=t.tool, xyz=tuple(_r(v) for v in t.xyz),
                          rpy=tuple(_r(v) for v in t.rpy), tol_xyz=_r(t.tol_xyz),
                          tol_rpy=_r(t.tol_rpy), world_xyz=tuple(_r(v) for v in t.world_xyz),
                          world_quat=tuple(_r(v) for v in t.world_quat))
                   for t in ref.targets]
        steps.append(Step(
            index=i, skill=ps.skill, args=list(ps.args),
            implementation=Implementation.model_validate(
                {"class": impl.class_, "sim": impl.sim, "params": impl.params}),
            initiation={k: _r(v) for k, v in sorted(ref.initiation.items())},
            termination={k: _r(v) for k, v in sorted(ref.termination.items())},
            targets=targets, segments=segs, events=events))
    action_cost, length = outcome.cost
    return Plan(problem=lp.model.name, robot=lp.manifest.model.robot.name, seed=seed,
                steps=steps, cost={"steps": float(len(outcome.plan)),
                                   "action_cost": _r(action_cost),
                                   "motion_length": _r(length)},
                facts=[json.loads(canonical_json(f.to_json())) for f in outcome.facts],
                replaced_places=replaced_places(outcome))


def replaced_places(outcome: Outcome) -> list[dict[str, object]]:
    """Navigation steps that did not stop at their place's nominal base pose."""
    return [{"step": i + 1, **ref.replaced} for i, ref in enumerate(outcome.refinements)
            if ref.replaced is not None]


def plan_pddl(outcome: Outcome) -> str:
    return "".join(f"({s.pddl()})\n" for s in outcome.plan) + \
        f"; cost = {outcome.cost[0]:g} (the sum of the skills' cost:)\n"


def write(lp: LoadedProblem, outcome: Outcome, settings: RefineSettings, out: Path,
          *, wall_s: float, extra_files: dict[str, bytes] | None = None,
          force: bool = False) -> Path:
    """Write the bundle for a solved outcome, atomically."""
    plan = build_plan(lp, outcome, settings.seed)
    tp = outcome.task
    files: dict[str, bytes] = {
        "domain.pddl": tp.domain_pddl().encode(),
        "problem.pddl": tp.problem_pddl().encode(),
        "plan.pddl": plan_pddl(outcome).encode(),
        "facts.json": canonical_json([f.to_json() for f in outcome.facts]),
    }
    inputs = input_files(lp)
    root = Path(os.path.commonpath([str(p.parent) for _, p in inputs]))
    records = []
    for role, path in inputs:
        data = path.read_bytes()
        original = path.relative_to(root).as_posix()
        rel = "inputs/" + original
        files[rel] = data
        records.append(InputFile(role=role, path=rel, original=original,
                                 sha256=sha256(data)))
    files.update(extra_files or {})
    info = BundleInfo(
        tasp_version=__version__, problem=lp.model.name, status="solved", seed=settings.seed,
        settings=json.loads(json.dumps({k: v for k, v in vars(settings).items()
                                        if k != "clock_start"})),
        statistics={**outcome.stats, "wall_s": round(wall_s, 3),
                    "cost_curve": outcome.cost_curve},
        inputs=records)
    return write_bundle(out, info, plan, files, force=force)
