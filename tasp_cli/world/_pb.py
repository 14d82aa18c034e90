"""PyBullet, imported once and quietly.

Why: pybullet prints from C (``pybullet build time`` on import, URDF parser warnings on
load) straight to the process's file descriptors, where ``sys.stdout`` redirection
cannot reach. A CLI whose stdout may be JSON cannot afford that, so the import and the
chatty calls run inside :func:`quiet`, which points fds 1 and 2 at /dev/null for the
duration. Importing this module is what makes the rest of ``tasp_cli.world`` heavy;
``tasp_cli/world/__init__.py`` imports it only on first use.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Silence C-level writes to stdout and stderr inside the block."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # no real descriptors (embedded interpreter): nothing to silence
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


with quiet():
    import pybullet as p

__all__ = ["p", "quiet"]
