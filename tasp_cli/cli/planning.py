"""``tasp plan``: a task plan, refined into a bundle (or the task plan alone)."""

from __future__ import annotations

import sys
import time
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from tasp_cli.cli.app import Format, app, reply, say, state, stderr
from tasp_cli.cli.options import ProblemArg, TimeLimitOpt

if TYPE_CHECKING:
    from tasp_cli.refine.settings import RefineSettings

#: Progress lines worth keeping on screen (the rest only updates the spinner).
_KEPT = ("task plan", "learned", "refinement failed", "back-jump", "giving up",
         "nothing learned", "note:")


class Replan(StrEnum):
    graph = "graph"
    root = "root"


_Planner = Annotated[str, typer.Option(
    "--planner", help="auto (optimal search, then lama-first with shortening), fd-opt, "
    "lama-first, or an installed unified-planning engine such as pyperplan.")]
_Force = Annotated[bool, typer.Option(
    "--force", help="Replace the bundle at -o even if it holds files it does not list "
    "(never a folder that is not a bundle).")]


@app.command()
def plan(
    problem: ProblemArg,
    task_only: Annotated[bool, typer.Option("--task-only", help="Stop at the task plan "
                                            "(no geometric refinement).")] = False,
    planner: _Planner = "auto",
    time_limit: TimeLimitOpt = None,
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
    replan: Annotated[Replan, typer.Option("--replan", help="After a failure, replan from "
                                           "the deepest refined node the new facts leave "
                                           "valid (graph) or from the start (root).")]
    = Replan.graph,
    storyboard: Annotated[bool, typer.Option("--storyboard", help="Add storyboard.png: a "
                                             "picture of the world after each step.")]
    = False,
    force: _Force = False,
) -> None:
    """Plan a problem: a task plan refined into an executable plan bundle.

    Writes the bundle atomically and prints its path (or, with --format json, the result
    document) on stdout; progress goes to stderr. Exit 3 when no task plan exists, 4
    when none can be refined geometrically (the step, the skill and the blamed objects
    are named), 5 at the time limit.

    Example: tasp plan problems/spot_erase_board.yaml -o out/spot --seed 0

    With --task-only, print the task plan only, one skill a line, with the manifest's
    skill names and declared arguments, e.g. Erase(b1, e1, p_b1); --format json: data
    {task_only, status, plan: [{step, skill, args, symbols, pddl}], length, cost,
    stats}. Exit 3 names each unreachable goal literal with the precondition nothing
    provides.

    Example: tasp plan --task-only problems/spot_erase_board.yaml
    """
    rep = reply("plan", fmt)
    start = state.get("started") or time.perf_counter()   # main(): the process start
    if time_limit is not None and time_limit != time_limit:
        raise typer.BadParameter("--time-limit must be a number of seconds, not nan")
    if time_limit == float("inf"):
        time_limit = None
    if task_only:
        _task_only(rep, problem, planner, time_limit, start, fmt)
        return
    from tasp_cli.refine.settings import RefineSettings

    settings = RefineSettings(seed=seed, time_limit=time_limit, learning=not no_learning,
                              anytime_plans=4 if anytime else 0, planner=planner,
                              clock_start=start, replan=replan.value)
    _refine(rep, problem, out, settings, fmt, storyboard=storyboard, force=force)


def _task_only(rep: Any, problem: Path, planner: str, time_limit: float | None,
               start: float, fmt: Format) -> None:
    from tasp_cli.refine.taskplan import plan_task

    result = plan_task(problem, planner, time_limit, since=start)
    rep.data = result.data
    if fmt is Format.text:
        sys.stdout.write("".join(f"{step}\n" for step in result.steps))
    rep.message = result.message
    say(rep.message)


def _refine(rep: Any, problem: Path, out: Path | None, settings: RefineSettings,
            fmt: Format, *, storyboard: bool, force: bool) -> None:
    """The full TASP pipeline: one request, one library call, the bundle path out."""
    from tasp_cli.refine.run import PlanRequest, run

    req = PlanRequest(problem=problem, out=out, settings=settings, storyboard=storyboard,
                      force=force)
    with stderr().status("planning...") as status:
        def progress(msg: str) -> None:
            status.update(msg)
            if msg.startswith(_KEPT):
                say(msg)

        report = run(req, progress)      # exit 4's diagnosis: the error's details
    st = report.summary["statistics"]
    rep.data = report.summary
    rep.message = (f"plan: {report.summary['length']} steps, {st['task_plans']} task "
                   f"plan(s), {st['facts']} fact(s) learned, {st['wall_s']:.2f} s")
    say(rep.message)
    if fmt is Format.text:
        sys.stdout.write(f"{report.bundle}\n")
