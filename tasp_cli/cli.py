"""The ``tasp`` command line: thin commands, stable exit codes, data only on stdout.

Human output (progress, messages, errors) goes to stderr (``console.py``); stdout
carries only data (JSON with ``--format json``, or a path), so shell pipelines can
rely on it. Every user error becomes a message and an exit code in one place,
``_run``; a bug keeps its traceback only under ``--debug`` (exit 1 otherwise).
Heavy libraries are imported inside the commands that need them.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sys
import time
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

# pydantic scans every installed distribution's entry points for plugins when the first
# model is built (~20-40 ms of every command); tasp's models use none. A user who sets
# the variable keeps their choice.
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")

import typer

from tasp_cli import __version__
from tasp_cli.errors import ExitCode, InputError, TaspError, UsageError

app = typer.Typer(
    name="tasp",
    help="Task and Skill Planning for robots with black-box skills.\n\n"
         "Exit codes: 0 success, 1 internal error, 2 invalid input, 3 no task plan, "
         "4 no geometric refinement, 5 time limit.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


class Format(StrEnum):
    text = "text"
    json = "json"


_state: dict[str, Any] = {"debug": False}


def _stderr() -> Any:
    from tasp_cli.console import stderr_console

    return stderr_console()


def _reply(command: str, fmt: Format) -> Any:
    """Start this invocation's result (written by ``_run`` on every outcome)."""
    from tasp_cli.result import Reply

    reply = Reply(command=command, json=fmt is Format.json)
    _state["reply"] = reply
    return reply


def _version_callback(value: bool) -> None:
    if value:
        sys.stdout.write(f"tasp {__version__}\n")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: Annotated[bool, typer.Option("--version", callback=_version_callback,
                                          is_eager=True, help="Print the version and exit.")]
    = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks of internal errors.")]
    = False,
) -> None:
    _state["debug"] = debug


@app.command()
def validate(
    files: Annotated[list[Path], typer.Argument(help="Manifest and problem YAML files.")],
    fmt: Annotated[Format, typer.Option("--format", help="text (stderr) or json (stdout).")]
    = Format.text,
) -> None:
    """Check manifests and problems; a problem validates its manifest too.

    Every error is printed as path:line:col: error: message. Exit 0 when all files are
    valid, 2 otherwise. With --format json, stdout holds one result document whose
    diagnostics list every {file, line, column, code, severity, message}.

    Example: tasp validate manifests/*.yaml problems/*.yaml
    """
    from tasp_cli.manifest.validate import validate_files

    reply = _reply("validate", fmt)
    console = _stderr()
    checked = []
    for res in validate_files(files):
        checked.append(res.to_json())
        reply.diagnostics += res.diagnostics
        if fmt is Format.text:
            for d in res.diagnostics:
                console.print(d.format(), markup=False)
            if res.ok:
                console.print(f"ok: {res.file}: {res.summary}", markup=False)
    n = sum(d.severity == "error" for d in reply.diagnostics)
    n_warn = len(reply.diagnostics) - n
    reply.data = {"files": checked, "errors": n, "warnings": n_warn}
    reply.message = f"{len(files)} file(s) valid" + (f", {n_warn} warning(s)" if n_warn else "")
    if fmt is Format.text and (n or n_warn):
        console.print(f"{n} error{'s' if n != 1 else ''} found" if n else
                      f"{n_warn} warning{'s' if n_warn != 1 else ''}", markup=False)
    if n:
        raise InputError([])


class SchemaKind(StrEnum):
    manifest = "manifest"
    result = "result"
    batch = "batch"



@app.command()
def schema(
    out: Annotated[Path | None, typer.Option("-o", "--out", help="Write to this file instead "
                                             "of stdout.")] = None,
    kind: Annotated[SchemaKind, typer.Option("--kind", help="manifest (manifests and "
                                             "problems), result (--format json output) or "
                                             "batch (tasp batch specs).")]
    = SchemaKind.manifest,
    fmt: Annotated[Format, typer.Option("--format", help="text (the schema itself) or json "
                                        "(a result document holding it).")] = Format.text,
) -> None:
    """Print a JSON Schema: of manifests and problems, or of --format json results.

    stderr names the copy inside the installed package, for a modeline such as
    '# yaml-language-server: $schema=PATH' in your own files.

    Example: tasp schema -o docs/tasp.schema.json

    Example: tasp schema --kind batch -o docs/batch.schema.json
    """
    from tasp_cli.atomic import write_text_atomic
    from tasp_cli.data import schema_file, schema_text

    reply = _reply("schema", fmt)
    text = schema_text(kind.value)
    packaged = schema_file(kind.value)
    reply.data = {"kind": kind.value, "packaged_file": str(packaged),
                  "out": str(out) if out else None, "schema": json.loads(text)}
    reply.message = f"{kind.value} schema; packaged copy: {packaged}"
    if out is not None:
        write_text_atomic(out, text)
        _stderr().print(f"wrote {out}", markup=False)
    elif fmt is Format.text:
        sys.stdout.write(text)
    _stderr().print(f"the packaged copy (for a $schema= modeline): {packaged}", markup=False)


@app.command()
def init(
    directory: Annotated[Path, typer.Argument(help="The project folder to create (new or "
                                              "empty).")],
    fmt: Annotated[Format, typer.Option("--format", help="text or json (stdout).")]
    = Format.text,
) -> None:
    """Start a project: a small manifest, problem, robot and schema that work as written.

    The folder must be new or empty (nothing is overwritten). stdout: the folder's path.

    Example: tasp init demo && cd demo && tasp plan problem.yaml -o out && tasp simulate out
    """
    from tasp_cli.data import init_project

    reply = _reply("init", fmt)
    files = init_project(directory)
    reply.data = {"directory": str(directory), "files": [str(f) for f in files]}
    reply.message = f"wrote {len(files)} files into {directory}"
    console = _stderr()
    console.print(reply.message + f"; next: cd {directory} && tasp plan problem.yaml -o out "
                  "&& tasp simulate out", markup=False)
    if fmt is Format.text:
        sys.stdout.write(f"{directory}\n")


@app.command("compile")
def compile_(
    problem: Annotated[Path, typer.Argument(help="Problem YAML file (names its manifest).")],
    out: Annotated[Path, typer.Option("-o", "--out", help="Directory for domain.pddl and "
                                      "problem.pddl (created if missing).")],
    fmt: Annotated[Format, typer.Option("--format", help="text or json (stdout).")]
    = Format.text,
) -> None:
    """Compile a problem and its manifest to PDDL: DIR/domain.pddl and DIR/problem.pddl.

    The files are plain PDDL (typing, negative preconditions, each skill's cost: as its
    action cost) that Fast Downward and unified-planning's PDDLReader read. stdout: the
    two paths, one per line
    (json: {domain, problem, objects, actions}).

    Example: tasp compile problems/spot_erase_board.yaml -o build/spot
    """
    from tasp_cli.refine.taskplan import compile_problem

    reply = _reply("compile", fmt)
    c = compile_problem(problem, out)
    reply.data = c.to_json()
    reply.message = f"compiled '{problem}': {c.objects} objects, {c.actions} action schemas"
    if fmt is Format.text:
        sys.stdout.write(f"{c.domain}\n{c.problem}\n")
        _stderr().print(reply.message, markup=False)


@app.command()
def plan(
    problem: Annotated[Path, typer.Argument(help="Problem YAML file (names its manifest).")],
    task_only: Annotated[bool, typer.Option("--task-only", help="Stop at the task plan "
                                            "(no geometric refinement).")] = False,
    planner: Annotated[str, typer.Option("--planner", help="auto (optimal search, then "
                                         "lama-first with shortening), fd-opt, lama-first, "
                                         "or an installed unified-planning engine such as "
                                         "pyperplan.")] = "auto",
    time_limit: Annotated[float | None, typer.Option("--time-limit", min=0.0,
                                                     help="Wall-clock failsafe in seconds "
                                                     "(exit 5 when reached).")] = None,
    fmt: Annotated[Format, typer.Option("--format", help="text (one step a line) or json.")]
    = Format.text,
    out: Annotated[Path | None, typer.Option("-o", "--out", help="Bundle directory "
                                             "(default: out/<problem file stem>).")] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of every sampler and planner.")]
    = 0,
    anytime: Annotated[bool, typer.Option("--anytime", help="Spend a further count budget "
                                          "on cheaper refinements.")] = False,
    no_learning: Annotated[bool, typer.Option("--no-learning", help="Do not learn "
                                              "obstruction facts (an ablation).")] = False,
    replan: Annotated[str, typer.Option("--replan", metavar="graph|root", help="After a "
                                        "failure, replan from the deepest refined node the "
                                        "new facts leave valid (graph) or from the start "
                                        "(root).")] = "graph",
    storyboard: Annotated[bool, typer.Option("--storyboard", help="Add storyboard.png: a "
                                             "picture of the world after each step.")]
    = False,
    force: Annotated[bool, typer.Option("--force", help="Replace the bundle at -o even if "
                                        "it holds files it does not list (never a folder "
                                        "that is not a bundle).")] = False,
) -> None:
    """Plan a problem: a task plan refined into an executable plan bundle.

    Writes the bundle atomically and prints its path (or, with --format json, the result
    document) on stdout; progress goes to stderr. With --task-only, print the task plan only, one
    skill a line. Exit 3 when no task plan exists, 4 when none can be refined
    geometrically (the step, the skill and the blamed objects are named), 5 at the time
    limit.

    Example: tasp plan problems/spot_erase_board.yaml -o out/spot --seed 0

    With --task-only:

    Steps use the manifest's skill names and declared arguments, e.g. Erase(b1, e1, p_b1);
    --format json: the result document, data {task_only, status, plan: [{step, skill,
    args, symbols, pddl}], length, cost, stats}. Exit 3 when no task plan exists (each
    unreachable goal literal is named with the precondition nothing provides), 5 when
    the time limit is reached.

    Example: tasp plan --task-only problems/spot_erase_board.yaml
    """
    from tasp_cli.refine.taskplan import plan_task

    reply = _reply("plan", fmt)
    start = _state.get("started") or time.perf_counter()   # main(): the process start
    if time_limit is not None and time_limit != time_limit:
        raise typer.BadParameter("--time-limit must be a number of seconds, not nan")
    if time_limit == float("inf"):
        time_limit = None
    if not task_only:
        if replan not in ("graph", "root"):
            raise typer.BadParameter(f"'{replan}' is not graph or root", param_hint="--replan")
        _refine(reply, problem, out, planner, seed, time_limit, anytime, no_learning, fmt,
                storyboard, force, start, replan)
        return
    result = plan_task(problem, planner, time_limit, since=start)
    reply.data = result.data
    if fmt is Format.text:
        sys.stdout.write("".join(f"{step}\n" for step in result.steps))
    reply.message = result.message
    _stderr().print(reply.message, markup=False)


@app.command()
def inspect(
    bundle: Annotated[Path, typer.Argument(help="A bundle directory written by tasp plan.")],
    fmt: Annotated[Format, typer.Option("--format", help="text (stderr) or json (stdout).")]
    = Format.text,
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

    reply = _reply("inspect", fmt)
    report = run_inspect(bundle, geometry=not no_geometry)
    reply.data = report.to_json()
    reply.message = report.headline(bundle)
    if fmt is Format.text:
        console = _stderr()
        for line in report.lines(bundle):
            console.print(line, markup=False)
    raise_if_bad(bundle, report)


class ExportTo(StrEnum):
    ros2 = "ros2"
    foxglove = "foxglove"


@app.command("export")
def export_(
    bundle: Annotated[Path, typer.Argument(help="A bundle directory written by tasp plan.")],
    to: Annotated[ExportTo, typer.Option("--to", help="ros2: a ROS 2 bag (MCAP) and a YAML "
                                         "per step; foxglove: an MCAP for Foxglove.")],
    out: Annotated[Path, typer.Option("-o", "--out", help="Output folder (absent or empty).")],
    fmt: Annotated[Format, typer.Option("--format", help="text (stderr) or json (stdout).")]
    = Format.text,
) -> None:
    """Export a plan bundle as ROS 2 messages (JointTrajectory, Path) or for Foxglove.

    Needs the ros extra (pip install 'tasp[ros]'); without it, exit 2 naming the
    command to run. The mapping of segments to controllers and of attach/detach to
    gripper commands is in docs/execution.md.

    Example: tasp export out/spot --to ros2 -o out/spot-ros2
    """
    from tasp_cli.export import export

    reply = _reply("export", fmt)
    res = export(bundle, to.value, out)
    reply.data = res.to_json()
    reply.message = (f"exported {bundle} to {to.value} in {out}: {res.messages} messages on "
                     f"{len(res.topics)} topics, {res.steps} steps, {res.duration_s:.1f} s")
    if fmt is Format.text:
        _stderr().print(reply.message, markup=False)


@app.command("simulate")
def simulate_(
    bundle: Annotated[Path, typer.Argument(help="A bundle directory written by tasp plan.")],
    perturb: Annotated[float, typer.Option("--perturb", min=0.0, metavar="SIGMA",
                                           help="Displace movable objects and supports by "
                                           "N(0, SIGMA) m before running (and observe poses "
                                           "with noise): execution-time adjustment.")] = 0.0,
    obs_noise: Annotated[float | None, typer.Option("--obs-noise", min=0.0, metavar="SIGMA",
                                                    help="Observation noise, m (default: a "
                                                    "quarter of --perturb).")] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the perturbation, the "
                                      "observation noise and every re-planning query.")] = 0,
    trust: Annotated[bool, typer.Option("--trust", help="Also run code the bundle names that "
                                        "is neither tasp's own nor an installed plugin.")]
    = False,
    record: Annotated[Path | None, typer.Option("--record", metavar="DIR",
                                                help="Write keyframes (PNG) before and after "
                                                "each step and a GIF of the run.")] = None,
    record_demos: Annotated[Path | None, typer.Option(
        "--record-demos", metavar="FILE", help="Append a demonstration of every executed "
        "skill to FILE (.jsonl, or .parquet with tasp[parquet]): docs/demonstrations.md.")]
    = None,
    explore: Annotated[float, typer.Option("--explore", min=0.0, metavar="SIGMA",
                                           help="Offset every tip target and base goal by "
                                           "N(0, SIGMA) m, so recorded demonstrations cover "
                                           "the envelope's surroundings.")] = 0.0,
    explore_skill: Annotated[list[str] | None, typer.Option(
        "--explore-skill", metavar="NAME", help="Explore only this skill's initiation "
        "(repeatable; default: every skill).")] = None,
    fmt: Annotated[Format, typer.Option("--format", help="text (stderr) or json (stdout).")]
    = Format.text,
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

    console = _stderr()
    reply = _reply("simulate", fmt)
    req = SimulateRequest(bundle=bundle, seed=seed, trust=trust, record=record,
                          perturbation=Perturbation.from_sigma(perturb, obs_noise),
                          record_demos=record_demos, explore=explore,
                          explore_skills=frozenset(explore_skill or ()))
    with console.status("simulating...") as status:
        def progress(msg: str) -> None:
            status.update(msg)
            if msg.startswith("warning"):
                console.print(msg, markup=False)

        report = simulate(req, progress)
    reply.data = report.to_json()
    reply.message = report.summary()
    if fmt is Format.text:
        for st in report.steps:
            mark = "ok" if st.ok else st.status
            extra = f" [re-planned: {', '.join(st.replanned)}]" if st.replanned else ""
            console.print(f"  {st.index + 1:>2}. {st.skill}({', '.join(st.args)}): {mark}"
                          f"{extra}{' - ' + st.reason if st.reason else ''}", markup=False)
            if st.traceback and _state["debug"]:   # skill code raised (skills/boundary.py)
                console.print(st.traceback.rstrip(), markup=False)
        for lit, ok in report.goal.items():
            console.print(f"  goal {lit}: {'holds' if ok else 'does not hold'}", markup=False)
        if record_demos is not None:
            console.print(f"  recorded {report.demos} demonstration(s) in {record_demos}",
                          markup=False)
        for path in report.records[-1:]:
            console.print(f"  recorded {len(report.records)} files in {record} ({path})",
                          markup=False)
        if report.success:  # a failure is reported once, as the error below
            console.print(f"simulate: {report.summary()} ({report.wall_s:.1f} s)",
                          markup=False)
    if not report.success:
        raise ExecutionFailed(report)


@app.command()
def view(
    bundle: Annotated[Path, typer.Argument(help="A bundle directory written by tasp plan.")],
    out: Annotated[Path, typer.Option("-o", "--out", help="The HTML file to write.")],
    report: Annotated[Path | None, typer.Option("--report", metavar="JSON", help="A `tasp "
                                                "simulate --format json` report: mark each "
                                                "step's outcome and the failed step.")]
    = None,
    fmt: Annotated[Format, typer.Option("--format", help="text (stderr) or json (stdout).")]
    = Format.text,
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

    reply = _reply("view", fmt)
    data = write_view(ViewRequest(bundle=bundle, out=out, report=report))
    reply.data = data
    reply.message = (f"wrote {out}: {data['steps']} steps, {data['duration_s']:.1f} s, "
                     f"{data['bytes'] / 1e6:.2f} MB")
    _stderr().print(reply.message, markup=False)


class BatchBackend(StrEnum):
    """tasp_cli.batch.run.Backend's values, here so that every other command starts
    without importing the batch package (typer needs the choices at definition)."""

    local = "local"
    ray = "ray"


@app.command()
def batch(
    inputs: Annotated[list[Path], typer.Argument(help="A batch spec (YAML), or problem "
                                                 "files (the short form).")],
    out: Annotated[Path | None, typer.Option("-o", "--out", help="Run directory: bundles, "
                                             "logs and the results table (default: "
                                             "out/<spec stem>, or out/batch).")] = None,
    seeds: Annotated[str | None, typer.Option("--seeds", help="Short form: seeds, e.g. "
                                              "1-20 or 0-4,9 (default 0).")] = None,
    time_limit: Annotated[float | None, typer.Option("--time-limit", min=0.0, help="Short "
                                                     "form: tasp plan --time-limit.")]
    = None,
    perturb: Annotated[list[float] | None, typer.Option("--perturb", min=0.0, metavar="SIGMA",
                                                        help="Short form: simulate each "
                                                        "bundle with this perturbation "
                                                        "(repeatable).")] = None,
    record: Annotated[bool, typer.Option("--record", help="Short form: record each "
                                         "simulation.")] = False,
    timeout: Annotated[float | None, typer.Option("--timeout", min=0.0, help="Short form: "
                                                  "kill an item's process after this many "
                                                  "seconds (default 600).")] = None,
    memory: Annotated[int | None, typer.Option("--memory", metavar="MIB", help="Short "
                                               "form: address-space limit per process.")]
    = None,
    jobs: Annotated[int | None, typer.Option("--jobs", "-j", min=1, help="Items at once "
                                             "(default: the number of cores).")] = None,
    backend: Annotated[BatchBackend, typer.Option("--backend", help="local (a process "
                                                  "pool) or ray.")] = BatchBackend.local,
    address: Annotated[str | None, typer.Option("--address", help="Ray: auto or "
                                                "ray://HOST:PORT (default: a new local "
                                                "instance).")] = None,
    retry_failed: Annotated[bool, typer.Option("--retry-failed", help="Run again the "
                                               "items whose row is not ok.")] = False,
    fmt: Annotated[Format, typer.Option("--format", help="text (stderr) or json (stdout).")]
    = Format.text,
) -> None:
    """Plan (and simulate) many problems and seeds, each item in its own process.

    Items already in RUN_DIR's table are skipped (their key hashes the problem's files,
    the options, the seed and the tasp version); --retry-failed runs the failed ones
    again. Writes RUN_DIR/results.parquet and results.jsonl; progress and a summary go
    to stderr, and --format json prints the summary on stdout. Exit 0 when every item is
    ok, 4 when some are not (the table says why), 2 for an invalid spec, 130 on Ctrl-C
    or SIGTERM (finished rows are kept; run again to resume).

    Example: tasp batch problems/bench/kuka_cook.yaml --seeds 1-20 -o out/kuka

    Example: tasp batch nightly.yaml -o /shared/runs/nightly --backend ray --address auto
    """
    from tasp_cli.batch.run import Backend, BatchRequest, run_batch
    from tasp_cli.batch.shortform import resolve
    from tasp_cli.cli_batch import BatchProgress, print_summary, report_json

    reply = _reply("batch", fmt)
    options = {"seeds": seeds, "time_limit": time_limit, "perturb": perturb,
               "record": record, "timeout": timeout, "memory_mib": memory}
    spec, base, loaded = resolve(inputs, options)
    run_dir = out or Path("out") / (inputs[0].stem if loaded else "batch")
    req = BatchRequest(spec, base, run_dir, Backend(backend.value), jobs, address,
                       retry_failed, loaded.where if loaded else None)
    # SIGTERM (a CI job cancelled, a pod evicted) stops the batch as Ctrl-C does: the
    # running items are killed, the finished rows kept, the table written.
    previous = None
    with contextlib.suppress(ValueError):  # not the main thread: a library caller's choice
        previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        with BatchProgress() as progress:
            report = run_batch(req, progress)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    print_summary(report)
    reply.data = report_json(report)
    reply.message = f"batch: {report.ran} item(s) run, {report.skipped} skipped"
    if report.interrupted:
        raise typer.Exit(130)
    if not report.all_ok:
        raise typer.Exit(int(ExitCode.REFINEMENT_FAILED))


def _interrupt(signum: int, frame: Any) -> None:
    del signum, frame
    raise KeyboardInterrupt


@app.command("learn-envelope")
def learn_envelope_(
    demos: Annotated[list[Path], typer.Argument(help="Demonstration files (.jsonl or "
                                                ".parquet): docs/demonstrations.md.")],
    manifest: Annotated[Path, typer.Option("--manifest", "-m", help="The manifest that "
                                           "declares the skill.")],
    skill: Annotated[str, typer.Option("--skill", help="The skill whose envelope to learn.")],
    out: Annotated[Path | None, typer.Option("-o", "--out", metavar="SNIPPET.yaml",
                                             help="Write the envelope snippet here "
                                             "(default: stdout).")] = None,
    merge: Annotated[bool, typer.Option("--merge", help="Replace the skill's envelope in "
                                        "the manifest in place (other lines and comments "
                                        "are kept).")] = False,
    coverage: Annotated[float, typer.Option("--coverage", min=0.5, max=1.0, help="Share of "
                                            "successful starts the initiation holds.")]
    = 0.95,
    termination_coverage: Annotated[float, typer.Option(
        "--termination-coverage", min=0.5, max=1.0, help="Share of successful ends the "
        "termination tolerance holds.")] = 0.99,
    holdout: Annotated[float, typer.Option("--holdout", min=0.0, max=0.5, help="Share of "
                                           "demonstrations held out to measure the fit.")]
    = 0.2,
    sweep_margin: Annotated[float, typer.Option("--sweep-margin", min=0.0, metavar="M",
                                                help="Padding around the swept points, m.")]
    = 0.01,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the held-out split.")] = 0,
    fmt: Annotated[Format, typer.Option("--format", help="text (stderr) or json (stdout).")]
    = Format.text,
) -> None:
    """Learn a skill's kinematic envelope from demonstrations of it.

    Fits, from the successful runs, the initiation (base region and tip target relative
    to the frames the skill's parameters name, tolerances holding --coverage of the
    successes, shrunk where failures concentrate), the termination given the
    initiation and a sweep box, and writes them as an 'envelope:' block in the manifest
    language, with the figures of the fit as comments; the block is validated against
    the manifest first. stdout: the snippet (without -o or --merge), or the report as
    JSON with --format json. Exit 0, or 2 for bad input (unknown skill, no
    demonstrations or no successful one, arguments that are not the skill's).

    Example: tasp learn-envelope demos.jsonl -m manifests/spot.yaml --skill Erase -o erase.yaml
    """
    from tasp_cli.learn.learner import LearnSettings
    from tasp_cli.learn.run import LearnRequest, learn_envelope

    reply = _reply("learn-envelope", fmt)
    settings = LearnSettings(coverage=coverage, termination_coverage=termination_coverage,
                             holdout=holdout, sweep_margin=sweep_margin, seed=seed)
    report = learn_envelope(LearnRequest(demos=demos, manifest=manifest, skill=skill,
                                         out=out, merge=merge, settings=settings))
    console = _stderr()
    ho = report.learned.held_out.to_json()
    console.print(f"learned {skill} from {report.learned.demos} demonstrations; held out: "
                  f"{ho['successes_inside']} of successes inside, {ho['failures_outside']} "
                  "of failures outside", markup=False)
    for path in report.written:
        console.print(f"  wrote {path}", markup=False)
    reply.data = report.to_json()
    reply.message = f"learned {skill} from {report.learned.demos} demonstrations"
    if fmt is Format.text and not report.written:
        sys.stdout.write(report.snippet)


def _refine(reply: Any, problem: Path, out: Path | None, planner: str, seed: int,
            time_limit: float | None, anytime: bool, no_learning: bool, fmt: Format,
            storyboard: bool, force: bool = False, start: float | None = None,
            replan: str = "graph") -> None:
    """The full TASP pipeline: one request, one library call, the bundle path out."""
    from tasp_cli.refine.run import PlanRequest, run
    from tasp_cli.refine.settings import RefineSettings

    console = _stderr()
    settings = RefineSettings(seed=seed, time_limit=time_limit, learning=not no_learning,
                              anytime_plans=4 if anytime else 0, planner=planner,
                              clock_start=start, replan=replan)
    req = PlanRequest(problem=problem, out=out, settings=settings, storyboard=storyboard,
                      force=force)
    with console.status("planning...") as status:
        def progress(msg: str) -> None:
            status.update(msg)
            if msg.startswith(("task plan", "learned", "refinement failed", "back-jump",
                               "giving up", "nothing learned", "note:")):
                console.print(msg, markup=False)

        report = run(req, progress)      # exit 4's diagnosis: the error's details
    st = report.summary["statistics"]
    reply.data = report.summary
    reply.message = (f"plan: {report.summary['length']} steps, {st['task_plans']} task "
                     f"plan(s), {st['facts']} fact(s) learned, {st['wall_s']:.2f} s")
    console.print(reply.message, markup=False)
    if fmt is Format.text:
        sys.stdout.write(f"{report.bundle}\n")


def _run(argv: list[str] | None = None) -> int:
    """Run the app; map every outcome to an exit code and, with --format json, to the
    one result document (``result.py``), written here whatever happened."""
    from tasp_cli.result import reply_from_argv

    args = list(sys.argv[1:] if argv is None else argv)
    _state.update(reply=None, error=None)
    code = int(ExitCode.INTERNAL)
    try:
        code = _dispatch(args)
    finally:  # a --debug traceback still propagates, after its document is written
        reply = _state["reply"] or reply_from_argv(args, _command_names())
        reply.finish(code, _state["error"] or sys.exc_info()[1])
    return code


def _command_names() -> list[str]:
    """Every command's name, as typer registered it (a new command needs no list)."""
    return [c.name or (c.callback.__name__ if c.callback else "")
            for c in app.registered_commands]


def _dispatch(args: list[str]) -> int:
    """Run the app once; user errors become a message on stderr and an exit code."""
    from typer.exceptions import TyperException

    try:
        code = app(args=args, standalone_mode=False, prog_name="tasp")
    except typer.Exit as exc:
        return int(exc.exit_code)
    except (typer.Abort, KeyboardInterrupt):
        _stderr().print("interrupted", markup=False)
        return 130
    except TyperException as exc:  # usage errors: bad option, missing argument
        fmt_msg = getattr(exc, "format_message", None)
        _state["error"] = UsageError(fmt_msg() if fmt_msg else str(exc))
        show = getattr(exc, "show", None)
        if show is not None:
            show(file=sys.stderr)
        else:
            sys.stderr.write(f"error: {exc}\n")
        return int(ExitCode.INVALID_INPUT)
    except InputError as exc:
        _state["error"] = exc
        console = _stderr()
        for d in exc.diagnostics:
            console.print(d.format(), markup=False)
        return int(exc.exit_code)
    except TaspError as exc:
        _state["error"] = exc
        _stderr().print(f"error: {exc}", markup=False)
        return int(exc.exit_code)
    except Exception as exc:
        if _state["debug"] or "--debug" in args:
            raise
        import traceback

        _state["error"] = exc
        _stderr().print("internal error (a bug in tasp; rerun with --debug for the "
                        "traceback):", markup=False)
        _stderr().print(traceback.format_exc().splitlines()[-1], markup=False)
        return int(ExitCode.INTERNAL)
    return int(code) if isinstance(code, int) else 0


def main() -> None:
    """The console entry point: run, flush, and leave without the interpreter's teardown.

    Why os._exit: tearing down numpy, PyBullet and OMPL's modules costs ~50 ms at every
    exit of `tasp plan` (measured), a twentieth of a small problem's whole run, and
    nothing is left to do by then: files are written and closed atomically, worlds and
    temporary folders are closed by their context managers, and tasp registers no
    atexit handlers. Library callers use `_run` (or the app) and keep a normal exit.
    """
    from tasp_cli import hardstop

    _state["started"] = hardstop.process_start()
    limit = hardstop.limit_from_argv(sys.argv[1:])
    if limit is not None and limit >= 0:   # a hard stop, start-up included (hardstop.py)
        hardstop.arm(limit, _state["started"])
    code = _run()
    # the run's translator process (symbolic/translator.py), ended and waited for so
    # that its CPU time counts as this process's (wait4, /usr/bin/time)
    end_translator = getattr(sys.modules.get("tasp_cli.symbolic.translator"), "shutdown", None)
    if end_translator is not None:
        end_translator()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):  # a closed pipe: nothing to say
            stream.flush()
    os._exit(code)


if __name__ == "__main__":
    main()
