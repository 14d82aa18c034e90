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
SCHEMA_FILES = {"manifest": "tasp.schema.json", "result": "tasp.result.schema.json",
                "batch": "tasp.batch.schema.json"}


def schema_file(kind: str) -> Path:
    """The packaged copy of the ``kind`` schema (``manifest``, ``result`` or ``batch``)."""
    return DATA / "schema" / SCHEMA_FILES[kind]


def schema_text(kind: str) -> str:
    """The ``kind`` schema, generated from the models (what the packaged copy must be)."""
    if kind == "result":
        from tasp_cli.result_models import result_schema_text

        return result_schema_text()
    if kind == "batch":
        from tasp_cli.batch.spec import json_schema_text as batch_schema_text

        return batch_schema_text()
    from tasp_cli.manifest.schema import json_schema_text

    return json_schema_text()


#: What ``tasp init`` writes: project path -> packaged file.
STARTER = {
    "README.md": DATA / "starter" / "README.md",
    "manifest.yaml": DATA / "starter" / "manifest.yaml",
    "problem.yaml": DATA / "starter" / "problem.yaml",
    "robots/kuka_iiwa_gripper.urdf": DATA / "robots" / "kuka_iiwa_gripper.urdf",
    "tasp.schema.json": DATA / "schema" / SCHEMA_FILES["manifest"],
}


def init_project(directory: Path) -> list[Path]:
    """Write the starter project into ``directory`` (new, or empty); return its files.

    Why all or nothing: the files are written into a hidden sibling folder and renamed
    into place at the end, so an interrupted init leaves no half project, and an existing
    non-empty folder is refused, never overwritten.
    """
    import os
    import shutil
    import tempfile

    from tasp_cli.errors import UserError

    directory = Path(directory)
    if directory.exists() and (not directory.is_dir() or any(directory.iterdir())):
        raise UserError(f"refusing to write into '{directory}': it exists and is not empty "
                        "(tasp init never overwrites files)")
    parent = directory.resolve().parent
    if not parent.is_dir():
        raise UserError(f"cannot create '{directory}': no folder '{parent}'")
    tmp = Path(tempfile.mkdtemp(prefix=f".{directory.name}.", dir=parent))
    try:
        for rel, src in STARTER.items():
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, tmp / rel)
        if directory.exists():
            directory.rmdir()
        os.replace(tmp, directory)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return [directory / rel for rel in STARTER]
