"""Import unified-planning without it reading or running anything from the user's folders.

Why: at import, ``unified_planning/__init__.py`` runs ``git describe --tags --dirty=-wip``
in the working directory (to name a development version): inside an untrusted checkout,
git reads that repository's configuration, and options such as ``core.fsmonitor`` run
commands from it. And creating its Environment reads ``up.ini``/``.up.ini`` from every
parent folder of the main script and ``~/up.ini``, ``~/.up.ini``, ``~/.uprc``, whose
``[engine ...]`` sections import any module they name. tasp needs neither: the version
string is unused and tasp chooses its engines itself. So the first import, and the
creation of the global Environment (whose factory imports the engine packages, which run
the same git command), run with that one git command refused (they catch the error and
keep their release version), and the configuration search is emptied before the
Environment exists.
"""

from __future__ import annotations

import subprocess
import threading
from typing import Any

_LOCK = threading.Lock()
_done = False


def _refuse_git_describe(real: Any) -> Any:
    def check_output(args: Any, *a: Any, **k: Any) -> Any:
        if isinstance(args, (list, tuple)) and list(args[:2]) == ["git", "describe"]:
            raise OSError("tasp does not run git while importing unified-planning")
        return real(args, *a, **k)
    return check_output


def import_unified_planning() -> None:
    """Import unified-planning and its engine factory safely (idempotent, thread-safe)."""
    global _done
    if _done:
        return
    with _LOCK:
        if _done:
            return
        real = subprocess.check_output
        subprocess.check_output = _refuse_git_describe(real)
        try:
            # engine packages (up_pyperplan...) run the same git command when the
            # factory imports them, which happens when the global Environment is made
            from unified_planning.engines import factory

            factory.get_possible_config_locations = lambda: []
            from unified_planning.environment import get_environment

            get_environment()
        finally:
            subprocess.check_output = real
        _done = True
