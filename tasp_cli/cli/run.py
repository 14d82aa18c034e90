"""Running the app once: every outcome becomes an exit code and one result document.

Every user error becomes a message and an exit code here; a bug keeps its traceback
only under ``--debug`` (exit 1 otherwise). Heavy libraries are imported inside the
commands that need them.
"""

from __future__ import annotations

import contextlib
import os
import sys

import typer

from tasp_cli.cli.app import app, state, stderr
from tasp_cli.errors import ExitCode, InputError, TaspError, UsageError


def _run(argv: list[str] | None = None) -> int:
    """Run the app; map every outcome to an exit code and, with --format json, to the
    one result document (``result.py``), written here whatever happened."""
    from tasp_cli.result import reply_from_argv

    args = list(sys.argv[1:] if argv is None else argv)
    state.update(reply=None, error=None, console=None)
    code = int(ExitCode.INTERNAL)
    try:
        code = _dispatch(args)
    finally:  # a --debug traceback still propagates, after its document is written
        reply = state["reply"] or reply_from_argv(args, _command_names())
        reply.finish(code, state["error"] or sys.exc_info()[1])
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
        stderr().print("interrupted", markup=False)
        return 130
    except TyperException as exc:  # usage errors: bad option, missing argument
        fmt_msg = getattr(exc, "format_message", None)
        state["error"] = UsageError(fmt_msg() if fmt_msg else str(exc))
        show = getattr(exc, "show", None)
        if show is not None:
            show(file=sys.stderr)
        else:
            sys.stderr.write(f"error: {exc}\n")
        return int(ExitCode.INVALID_INPUT)
    except InputError as exc:
        state["error"] = exc
        console = stderr()
        for d in exc.diagnostics:
            console.print(d.format(), markup=False)
        return int(exc.exit_code)
    except TaspError as exc:
        state["error"] = exc
        stderr().print(f"error: {exc}", markup=False)
        return int(exc.exit_code)
    except Exception as exc:
        if state["debug"] or "--debug" in args:
            raise
        import traceback

        state["error"] = exc
        stderr().print("internal error (a bug in tasp; rerun with --debug for the "
                        "traceback):", markup=False)
        stderr().print(traceback.format_exc().splitlines()[-1], markup=False)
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

    state["started"] = hardstop.process_start()
    limit = hardstop.limit_from_argv(sys.argv[1:])
    if limit is not None and limit >= 0:   # a hard stop, start-up included (hardstop.py)
        hardstop.arm(limit, state["started"])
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

