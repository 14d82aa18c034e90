"""The ``tasp`` command line: thin commands, stable exit codes, data only on stdout.

``app.py`` holds the typer app and what commands share; each command module registers
its commands on it, and --help lists them in the order of ``COMMAND_MODULES``;
``run.py`` maps every outcome to an exit code and writes the ``--format json``
document. A command parses its options, calls one library function and renders the
result (``render.py``, ``batch_view.py``).
"""

from __future__ import annotations

import importlib

from tasp_cli.cli.app import app
from tasp_cli.cli.run import _run, main

#: The modules that register commands, in --help order (typer keeps registration order).
COMMAND_MODULES = ("inputs", "planning", "bundles", "batching", "learning")
for _name in COMMAND_MODULES:
    importlib.import_module(f"{__name__}.{_name}")

__all__ = ["COMMAND_MODULES", "_run", "app", "main"]
