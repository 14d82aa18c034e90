"""How a snippet names a skill parameter: the one place that knows the notation.

The manifest language writes parameter references with a sigil (``?door`` or
``$door``); which one is the loader's business (``manifest.common.REF_PATTERN``). The
snippet writer asks here, so learned snippets always validate with the loader they
are written for.
"""

from __future__ import annotations

import re

from tasp_cli.manifest.common import REF_PATTERN

#: the sigil the loader accepts in front of a parameter name
SIGIL = next((s for s in ("$", "?") if re.match(REF_PATTERN, f"{s}x")), "?")


def param(name: str) -> str:
    """A reference to skill parameter ``name`` as the manifest language writes it."""
    return f"{SIGIL}{name}"
