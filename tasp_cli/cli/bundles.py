"""Commands on a plan bundle: inspect, export, simulate, view."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from tasp_cli.cli import render
from tasp_cli.cli.app import Format, app, reply, say, state, stderr
from tasp_cli.cli.options import BundleArg, FormatOpt


@app.command()
def inspect(
    bundle: BundleArg,
    fmt: FormatOpt = Format.text,
    no_geometry: Annotated[bool, typer.Option("--no-geometry", help="Skip re-checking the "
                                              "trajectories for collisions.")] = False,
) -> None:
    """Summarise a plan bundle and re-check it.

    Verifies every file's hash, re-validates plan.pddl against the bundle's PDDL with
    unified-planning's PlanValidator, checks every trajectory point against the joint,
    velocity and acceleration limits and re-checks every trajectory for collisions in a
    fresh world built from the bundle's copy of the inputs. Exit 2 on any mismatch.

    Example: tasp inspect out/spot --format json
    """
    from tasp_cli.refine.verify import inspect as run_inspect
    from tasp_cli.refine.verify import raise_if_bad

    rep = reply("inspect", fmt)
    report = run_inspect(bundle, geometry=not no_geometry)
    rep.data = report.to_json()
    rep.message = report.headline(bundle)
    if fmt is Format.text:
        for line in report.lines(bundle):
            say(line)
    raise_if_bad(bundle, report)


class ExportTo(StrEnum):
    ros2 = "ros2"
    foxglove = "foxglove"


@app.command("export")
def export_(
    bundle: BundleArg,
    to: Annotated[ExportTo, typer.Option("--to", help="ros2: a ROS 2 bag (MCAP) and a YAML "
                                         "per step; foxglove: an MCAP for Foxglove.")],
    out: Annotated[Path, typer.Option("-o", "--out", help="Output folder (absent or empty).")],
    fmt: FormatOpt = Format.text,
) -> None:
    """Export a plan bundle as ROS 2 messages (JointTrajectory, Path) or for Foxglove.

    Needs the ros extra (pip install 'tasp[ros]'); without it, exit 2 naming the
    command to run. The mapping of segments to controllers and of attach/detach to
    gripper commands is in docs/execution.md.

    Example: tasp export out/spot --to ros2 -o out/spot-ros2
    """
    from tasp_cli.export import export

    rep = reply("export", fmt)
    res = export(bundle, to.value, out)
    rep.data = res.to_json()
    rep.message = (f"exported {bundle} to {to.value} in {out}: {res.messages} messages on "
                   f"{len(res.topics)} topics, {res.steps} steps, {res.duration_s:.1f} s")
    if fmt is Format.text:
        say(rep.message)


_Perturb = Annotated[float, typer.Option(
    "--perturb", min=0.0, metavar="SIGMA", help="Displace movable objects and supports by "
    "N(0, SIGMA) m before running (and observe poses with noise): execution-time "
    "adjustment.")]
_ObsNoise = Annotated[float | None, typer.Option(
    "--obs-noise", min=0.0, metavar="SIGMA", help="Observation noise, m (default: a quarter "
    "of --perturb).")]
_SimSeed = Annotated[int, typer.Option(
    "--seed", help="Seed of the perturbation, the observation noise and every re-planning "
    "query.")]
_Trust = Annotated[bool, typer.Option(
    "--trust", help="Also run code the bundle names that is neither tasp's own nor an "
    "installed plugin.")]
_Record = Annotated[Path | None, typer.Option(
    "--record", metavar="DIR", help="Write keyframes (PNG) before and after each step and a "
    "GIF of the run.")]
_RecordDemos = Annotated[Path | None, typer.Option(
    "--record-demos", metavar="FILE", help="Append a demonstration of every executed skill "
    "to FILE (.jsonl, or .parquet with tasp[parquet]): docs/demonstrations.md.")]
_Explore = Annotated[float, typer.Option(
    "--explore", min=0.0, metavar="SIGMA", help="Offset every tip target and base goal by "
    "N(0, SIGMA) m, so recorded demonstrations cover the envelope's surroundings.")]
_ExploreSkill = Annotated[list[str] | None, typer.Option(
    "--explore-skill", metavar="NAME", help="Explore only this skill's initiation "
    "(repeatable; default: every skill).")]


@app.command("simulate")
def simulate_(
    bundle: BundleArg,
    perturb: _Perturb = 0.0,
    obs_noise: _ObsNoise = None,
    seed: _SimSeed = 0,
    trust: _Trust = False,
    record: _Record = None,
    record_demos: _RecordDemos = None,
    explore: _Explore = 0.0,
    explore_skill: _ExploreSkill = None,
    fmt: FormatOpt = Format.text,
) -> None:
    """Run a plan bundle in simulation: heads, skills, tails, with checks after each skill.

    Rebuilds the bundle's world with physics, runs each step's head motion, the skill's
    simulated implementation (tasp's own or an installed 'tasp.skills' plugin; any other
    module:callable only with --trust) and its tail, and checks the termination envelope
    and attribute classifiers. With --perturb the objects start displaced and each step
    re-resolves its envelope targets against observed poses and re-plans its motions (not
    the task). stdout: nothing in text mode (per-step lines go to stderr); the per-step
    report as JSON with --format json. Exit 0 when every step succeeds and the goal holds,
    4 when a step fails (named, with the skill and the reason), 2 for a corrupt or
    incomplete bundle or untrusted code.

    Example: tasp simulate out/spot --perturb 0.02 --seed 3 --format json
    """
    from tasp_cli.simulate.report import ExecutionFailed
    from tasp_cli.simulate.run import simulate
    from tasp_cli.simulate.settings import Perturbation, SimulateRequest

    rep = reply("simulate", fmt)
    req = SimulateRequest(bundle=bundle, seed=seed, trust=trust, record=record,
                          perturbation=Perturbation.from_sigma(perturb, obs_noise),
                          record_demos=record_demos, explore=explore,
                          explore_skills=frozenset(explore_skill or ()))
    with stderr().status("simulating...") as status:
        def progress(msg: str) -> None:
            status.update(msg)
            if msg.startswith("warning"):
                say(msg)

        report = simulate(req, progress)
    rep.data = report.to_json()
    rep.message = report.summary()
    if fmt is Format.text:
        render.simulation(report, debug=state["debug"], record=record,
                          record_demos=record_demos)
    if not report.success:
        raise ExecutionFailed(report)


@app.command()
def view(
    bundle: BundleArg,
    out: Annotated[Path, typer.Option("-o", "--out", help="The HTML file to write.")],
    report: Annotated[Path | None, typer.Option("--report", metavar="JSON", help="A `tasp "
                                                "simulate --format json` report: mark each "
                                                "step's outcome and the failed step.")]
    = None,
    fmt: FormatOpt = Format.text,
) -> None:
    """Write one self-contained HTML page that plays the bundle's plan in 3D (three.js).

    The page needs no network and no file beside it: the world and the robot, every step
    animated on a timeline (play, pause, scrub), the step list with skill names and
    classes, head, skill, tail and navigate segments coloured apart, learned facts on the
    objects they name and, with --report, each step's outcome with the failed step
    highlighted. Exit 2 for a corrupt bundle or a report of another plan.

    Example: tasp view out/spot -o spot.html
    """
    from tasp_cli.view.run import ViewRequest, write_view

    rep = reply("view", fmt)
    data = write_view(ViewRequest(bundle=bundle, out=out, report=report))
    rep.data = data
    rep.message = (f"wrote {out}: {data['steps']} steps, {data['duration_s']:.1f} s, "
                   f"{data['bytes'] / 1e6:.2f} MB")
    say(rep.message)
