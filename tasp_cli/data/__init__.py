"""Files tasp ships inside the package: the JSON Schemas, and (``tasp init``) a starter
project. Located from this module, so they are found in a wheel as in a checkout.

Why copies of the schemas in the package: a user's own YAML file needs a schema file to
point its editor modeline at, and after ``pip install`` the repository's ``docs/`` is
not there. The copies are generated (``tasp schema --kind K -o PATH``); a test fails when
one is stale.
"""

from __future__ import annotations

from pathlib import Path

DATA = Path(__file__).resolve().parent
SCHEMA_FILES = {"manifest": "tasp.schema.json", "result": "tasp.result.schema.json"}


def schema_file(kind: str) -> Path:
    """The packaged copy of the ``kind`` schema (``manifest`` or ``result``)."""
    return DATA / "schema" / SCHEMA_FILES[kind]


def schema_text(kind: str) -> str:
    """The ``kind`` schema, generated from the models (what the packaged copy must be)."""
    if kind == "result":
        from tasp_cli.result_models import result_schema_text

        return result_schema_text()
    from tasp_cli.manifest.schema import json_schema_text

    return json_schema_text()
