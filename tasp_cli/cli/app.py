"""The typer app every command registers on, and what the commands share.

Human output (progress, messages, errors) goes to stderr (``console.py``); stdout
carries only data (JSON with ``--format json``, or a path), so shell pipelines can
rely on it. A command fills the invocation's ``Reply`` (:func:`reply`); ``run.py``
writes it and maps every outcome to an exit code.
"""

from __future__ import annotations

import os
import sys
from enum import StrEnum
from typing import Annotated, Any

# pydantic scans every installed distribution's entry points for plugins when the first
# model is built (~20-40 ms of every command); tasp's models use none. A user who sets
# the variable keeps their choice.
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")

import typer

from tasp_cli import __version__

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


#: This invocation's state: --debug, the Reply, the error, the process start.
state: dict[str, Any] = {"debug": False}


def stderr() -> Any:
    """This invocation's console on stderr, made on first use (--help needs none) and
    then shared, so lines printed during a spinner go through the spinner's console."""
    if state.get("console") is None:
        from tasp_cli.console import stderr_console

        state["console"] = stderr_console()
    return state["console"]


def say(message: str) -> None:
    """One plain line on stderr (no rich markup: names may hold brackets)."""
    stderr().print(message, markup=False)


def reply(command: str, fmt: Format) -> Any:
    """Start this invocation's result (written by ``run.py`` on every outcome)."""
    from tasp_cli.result import Reply

    rep = Reply(command=command, json=fmt is Format.json)
    state["reply"] = rep
    return rep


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
    state["debug"] = debug
