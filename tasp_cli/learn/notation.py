"""How a snippet names a skill parameter: the one place in ``learn`` that knows it.

The manifest language's own helper (``manifest.common.param_ref``) decides the
notation (``$name``); the snippet writer asks here, so learned snippets always
validate with the loader they are written for.
"""

from __future__ import annotations

from tasp_cli.manifest.common import param_ref


def param(name: str) -> str:
    """A reference to skill parameter ``name`` as the manifest language writes it."""
    return param_ref(name)
