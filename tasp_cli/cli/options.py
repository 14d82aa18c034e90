"""The arguments and options several commands share, declared once.

Why aliases: the same option must read the same in every command's --help (and take
the same values), and a command's signature stays a list of what it needs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from tasp_cli.cli.app import Format

#: --format for commands whose text output goes to stderr.
FormatOpt = Annotated[Format, typer.Option("--format", help="text (stderr) or json "
                                           "(stdout).")]
#: A plan bundle, the input of inspect, export, simulate and view.
BundleArg = Annotated[Path, typer.Argument(help="A bundle directory written by tasp plan.")]
#: A problem file, the input of compile and plan.
ProblemArg = Annotated[Path, typer.Argument(help="Problem YAML file (names its manifest).")]
#: tasp plan's failsafe (nan is refused by the command, inf means none).
TimeLimitOpt = Annotated[float | None, typer.Option("--time-limit", min=0.0,
                                                    help="Wall-clock failsafe in seconds "
                                                    "(exit 5 when reached).")]
