"""The console entry point (``tasp``): answers ``tasp --version`` before any import.

Why a module of its own: ``cli/`` builds the typer app when it is imported, and typer
(with click, and pydantic for its parameter coercion) costs about 0.1 s of CPU before
the first line of a command runs; printing the version needs none of it. Every other
invocation goes to ``cli.main`` unchanged, so the app alone parses arguments.
"""

from __future__ import annotations

import sys


def main() -> None:
    if sys.argv[1:] == ["--version"]:
        from tasp_cli import __version__

        sys.stdout.write(f"tasp {__version__}\n")
        sys.stdout.flush()
        return
    from tasp_cli.cli import main as cli_main

    cli_main()


if __name__ == "__main__":
    main()
