"""The viewer page: one HTML file holding three.js, the viewer's script and the plan.

Why one file: CI artifacts and robot labs are often offline, and a page that loads
nothing (no CDN, no file beside it) opens anywhere, from ``file://`` too. three.js is
vendored in the package data (``tasp_cli/data/viewer``, rebuilt by
``scripts/viewer/vendor_three.sh``); the data is JSON in a non-executed script tag, with
``<`` escaped so that no string of the bundle can close the tag.
"""

from __future__ import annotations

import json
from importlib import resources
from typing import Any

#: The viewer's data format (``data.format``/``version`` in the page).
VIEW_FORMAT, VIEW_VERSION = "tasp-view", 1


def _asset(name: str) -> str:
    return resources.files("tasp_cli.data").joinpath("viewer", name).read_text(encoding="utf-8")


def render_page(data: dict[str, Any]) -> str:
    """The HTML text of the page showing ``data``."""
    three = _asset("three-tasp.min.js")
    app = _asset("viewer.js")
    for name, js in (("three-tasp.min.js", three), ("viewer.js", app)):
        if "</script" in js.lower():   # would end the inline script early
            raise ValueError(f"tasp_cli/data/viewer/{name} holds '</script'")
    payload = json.dumps({"format": VIEW_FORMAT, "version": VIEW_VERSION, **data},
                         sort_keys=True, separators=(",", ":"), allow_nan=False)
    payload = payload.replace("<", "\\u003c")
    title = f"tasp view: {data.get('problem', '')}".replace("&", "&amp;").replace("<", "&lt;")
    html = _asset("viewer.html")
    return (html.replace("@@TITLE@@", title)
                .replace("@@CSS@@", _asset("viewer.css"))
                .replace("/*@@THREE@@*/", three)
                .replace("/*@@APP@@*/", app)
                .replace("@@DATA@@", payload))
