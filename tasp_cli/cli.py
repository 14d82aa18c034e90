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
import sys
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

# pydantic scans every installed distribution's entry points for plugins when the first
# model is built (~20-40 ms of every command); tasp's models use none. A user who sets
# the variable keeps their choice.
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")

import typer

from tasp_cli import __version__
from tasp_cli.errors import ExitCode, InputError, RefinementError, TaspError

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


def _emit_json(data: Any) -> None:
    sys.stdout.write(json.dumps(data, indent=2, sort_keys=False) + "\n")
    sys.stdout.flush()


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
    valid, 2 otherwise. With --format json, stdout holds a list of
    {file, line, column, code, severity, message}.

    Example: tasp validate manifests/*.yaml problems/*.yaml
    """
    from tasp_cli.manifest.load import LoadedProblem, load_any

    diags: list[Any] = []
    warned: list[Any] = []        # warnings (severity "warning"): reported, exit 0
    console = _stderr()
    for path in files:
        try:
            loaded = load_any(path)
        except InputError as exc:
            fresh = [d for d in exc.diagnostics if d not in diags]  # a shared manifest once
            diags.extend(fresh)
            if fmt is Format.text:
                for d in fresh:
                    console.print(d.format(), markup=False)
            continue
        if isinstance(loaded, LoadedProblem):
            warnings = _place_warnings(loaded)
            warned.extend(warnings)
            if fmt is Format.text:
                for d in warnings:
                    console.print(d.format(), markup=False)
        if fmt is Format.text:
            if isinstance(loaded, LoadedProblem):
                what = (f"problem '{loaded.model.name}' ({len(loaded.model.objects)} objects, "
                        f"manifest {loaded.manifest.path.name})")
            else:
                what = (f"manifest for robot '{loaded.model.robot.name}' "
                        f"({len(loaded.model.skills)} skills)")
            console.print(f"ok: {path}: {what}", markup=False)
    if fmt is Format.json:
        _emit_json([d.to_json() for d in [*diags, *warned]])
    if diags:
        if fmt is Format.text:
            n = len(diags)
            console.print(f"{n} error{'s' if n != 1 else ''} found", markup=False)
        raise typer.Exit(int(ExitCode.INVALID_INPUT))


def _place_warnings(lp: Any) -> list[Any]:
    """Warnings about places' nominal base poses (manifest/check_places.py)."""
    from tasp_cli.manifest.check_places import place_warnings

    return place_warnings(lp)


@app.command()
def schema(
    out: Annotated[Path | None, typer.Option("-o", "--out", help="Write to this file instead "
                                             "of stdout.")] = None,
) -> None:
    """Print the JSON Schema of manifests and problems (both document kinds).

    Example: tasp schema -o docs/tasp.schema.json
    """
    from tasp_cli.atomic import write_text_atomic
    from tasp_cli.manifest.schema import json_schema_text

    text = json_schema_text()
    if out is None:
        sys.stdout.write(text)
    else:
        write_text_atomic(out, text)
        _stderr().print(f"wrote {out}", markup=False)


@app.command("compile")
def compile_(
    problem: Annotated[Path, typer.Argument(help="Problem YAML file (names its manifest).")],
    out: Annotated[Path, typer.Option("-o", "--out", help="Directory for domain.pddl and "
                                      "problem.pddl (created if missing).")],
    fmt: Annotated[Format, typer.Option("--format", help="text or json (stdout).")]
    = Format.text,
) -> None:
    """Compile a problem and its manifest to PDDL: DIR/domain.pddl and DIR/problem.pddl.

    The files are plain PDDL (typing, negative preconditions, unit action costs) that Fast
    Downward and unified-planning's PDDLReader read. stdout: the two paths, one per line
    (json: {domain, problem, objects, actions}).

    Example: tasp compile problems/spot_erase_board.yaml -o build/spot
    """
    from tasp_cli.symbolic.task import TaskProblem

    tp = TaskProblem.from_file(problem)
    domain, prob = tp.write_pddl(out)
    n_obj, n_act = len(tp.task.objects), len(tp.task.actions)
    if fmt is Format.json:
        _emit_json({"domain": str(domain), "problem": str(prob), "objects": n_obj,
                    "actions": n_act})
    else:
        sys.stdout.write(f"{domain}\n{prob}\n")
        _stderr().print(f"compiled '{problem}': {n_obj} objects, {n_act} action schemas",
                        markup=False)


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
) -> None:
    """Plan a problem: a task plan refined into an executable plan bundle.

    Writes the bundle atomically and prints its path (or, with --format json, a summary)
    on stdout; progress goes to stderr. With --task-only, print the task plan only, one
    skill a line. Exit 3 when no task plan exists, 4 when none can be refined
    geometrically (the step, the skill and the blamed objects are named), 5 at the time
    limit.

    Example: tasp plan problems/spot_erase_board.yaml -o out/spot --seed 0

    With --task-only:

    Steps use the manifest's skill names and declared arguments, e.g. Erase(b1, e1, p_b1);
    --format json gives {status, plan: [{skill, args, symbols, pddl}], length, stats}.
    Exit 3 when no task plan exists (the reason names goal literals no skill achieves),
    5 when the time limit is reached.

    Example: tasp plan --task-only problems/spot_erase_board.yaml
    """
    import time

    from tasp_cli.errors import InternalError, NoTaskPlanError, TimeLimitError
    from tasp_cli.symbolic.results import SolveStatus
    from tasp_cli.symbolic.task import TaskProblem

    start = time.perf_counter()
    if not task_only:
        if replan not in ("graph", "root"):
            raise typer.BadParameter(f"'{replan}' is not graph or root", param_hint="--replan")
        _refine(problem, out, seed, time_limit, anytime, no_learning, fmt, storyboard,
                replan)
        return
    tp = TaskProblem.from_file(problem)
    left = None if time_limit is None else max(time_limit - (time.perf_counter() - start), 0.0)
    result = tp.solve(planner, time_limit=left)
    if result.status is SolveStatus.UNSOLVABLE:
        raise NoTaskPlanError(result.reason)
    if result.status is SolveStatus.TIMEOUT:
        limit = f" of {time_limit:g} s" if time_limit is not None else ""
        raise TimeLimitError(f"time limit{limit} reached ({result.reason})")
    if result.status is not SolveStatus.SOLVED:
        raise InternalError(f"planner '{planner}' failed: {result.reason}")
    if fmt is Format.json:
        _emit_json(result.to_json())
    else:
        sys.stdout.write("".join(f"{step}\n" for step in result.plan))
    s = result.stats
    quality = "optimal" if s.optimal else (
        f"shortened from {s.shortened_from}" if s.shortened_from else "satisficing")
    _stderr().print(f"task plan: {len(result.plan)} steps ({quality}; planner {s.planner}, "
                    f"{s.calls} call{'s' if s.calls != 1 else ''}, "
                    f"{s.compile_s + s.solve_s:.2f} s)", markup=False)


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
    unified-planning's PlanValidator and re-checks every trajectory for collisions in a
    fresh world built from the bundle's copy of the inputs. Exit 2 on any mismatch.

    Example: tasp inspect out/spot --format json
    """
    from tasp_cli.refine.verify import inspect as run_inspect
    from tasp_cli.refine.verify import raise_if_bad

    report = run_inspect(bundle, geometry=not no_geometry)
    s = report.summary
    if fmt is Format.json:
        _emit_json({**s, "problems": report.problems})
    else:
        console = _stderr()
        console.print(f"bundle {bundle}: problem '{s['problem']}', {len(s['steps'])} steps, "
                      f"seed {s['seed']}, tasp {s['tasp_version']}", markup=False)
        for st in s["steps"]:
            refined = (f"; refined in {st['refine_s']:.2f} s, {st['attempts']} attempt(s)"
                       if st.get("refine_s") is not None else "")
            console.print(f"  {st['index'] + 1:>2}. {st['skill']}({', '.join(st['args'])})"
                          f"  [{st['class']}; {' | '.join(st['segments'])}; "
                          f"{st['duration_s']:.1f} s{refined}]", markup=False)
        for f in s["facts"]:
            console.print(f"  learned: {f['fact']} (at step {f['found_at_step']}: "
                          f"{f['why']})", markup=False)
        phases = s["statistics"].get("phases_s", {})
        if phases:
            console.print("  time: " + ", ".join(f"{k} {v:.2f} s" for k, v in phases.items())
                          + f"; wall {s['statistics'].get('wall_s', 0):.2f} s", markup=False)
        console.print("  checks: " + ", ".join(f"{k} {v}" for k, v in s["checks"].items()),
                      markup=False)
    raise_if_bad(bundle, report)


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
    req = SimulateRequest(bundle=bundle, seed=seed, trust=trust, record=record,
                          perturbation=Perturbation.from_sigma(perturb, obs_noise))
    with console.status("simulating...") as status:
        def progress(msg: str) -> None:
            status.update(msg)
            if msg.startswith("warning"):
                console.print(msg, markup=False)

        report = simulate(req, progress)
    if fmt is Format.json:
        _emit_json(report.to_json())
    else:
        for st in report.steps:
            mark = "ok" if st.ok else st.status
            extra = f" [re-planned: {', '.join(st.replanned)}]" if st.replanned else ""
            console.print(f"  {st.index + 1:>2}. {st.skill}({', '.join(st.args)}): {mark}"
                          f"{extra}{' - ' + st.reason if st.reason else ''}", markup=False)
        for lit, ok in report.goal.items():
            console.print(f"  goal {lit}: {'holds' if ok else 'does not hold'}", markup=False)
        for path in report.records[-1:]:
            console.print(f"  recorded {len(report.records)} files in {record} ({path})",
                          markup=False)
        if report.success:  # a failure is reported once, as the error below
            console.print(f"simulate: {report.summary()} ({report.wall_s:.1f} s)",
                          markup=False)
    if not report.success:
        raise ExecutionFailed(report)


def _refine(problem: Path, out: Path | None, seed: int, time_limit: float | None,
            anytime: bool, no_learning: bool, fmt: Format, storyboard: bool,
            replan: str = "graph") -> None:
    """The full TASP pipeline: one request, one library call, the bundle path out."""
    from tasp_cli.refine.run import PlanRequest, run
    from tasp_cli.refine.settings import RefineSettings

    console = _stderr()
    settings = RefineSettings(seed=seed, time_limit=time_limit, learning=not no_learning,
                              anytime_plans=4 if anytime else 0, replan=replan)
    req = PlanRequest(problem=problem, out=out, settings=settings, storyboard=storyboard)
    with console.status("planning...") as status:
        def progress(msg: str) -> None:
            status.update(msg)
            if msg.startswith(("task plan", "learned", "refinement failed", "back-jump",
                               "giving up", "nothing learned", "note:")):
                console.print(msg, markup=False)

        try:
            report = run(req, progress)
        except RefinementError as exc:
            if fmt is Format.json and exc.data is not None:
                _emit_json(exc.data)      # the diagnosis as data; the message on stderr
            raise
    st = report.summary["statistics"]
    console.print(f"plan: {report.summary['length']} steps, {st['task_plans']} task plan(s), "
                  f"{st['facts']} fact(s) learned, {st['wall_s']:.2f} s", markup=False)
    if fmt is Format.json:
        _emit_json(report.summary)
    else:
        sys.stdout.write(f"{report.bundle}\n")


def _run(argv: list[str] | None = None) -> int:
    """Run the app; map every outcome to an exit code."""
    from typer.exceptions import TyperException

    try:
        code = app(args=argv, standalone_mode=False, prog_name="tasp")
    except typer.Exit as exc:
        return int(exc.exit_code)
    except typer.Abort:
        _stderr().print("interrupted", markup=False)
        return 130
    except TyperException as exc:  # usage errors: bad option, missing argument
        show = getattr(exc, "show", None)
        if show is not None:
            show(file=sys.stderr)
        else:
            sys.stderr.write(f"error: {exc}\n")
        return int(ExitCode.INVALID_INPUT)
    except KeyboardInterrupt:
        _stderr().print("interrupted", markup=False)
        return 130
    except InputError as exc:
        console = _stderr()
        for d in exc.diagnostics:
            console.print(d.format(), markup=False)
        return int(exc.exit_code)
    except TaspError as exc:
        _stderr().print(f"error: {exc}", markup=False)
        return int(exc.exit_code)
    except Exception:
        if _state["debug"] or "--debug" in (argv or sys.argv):
            raise
        import traceback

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
    code = _run()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):  # a closed pipe: nothing to say
            stream.flush()
    os._exit(code)


if __name__ == "__main__":
    main()
