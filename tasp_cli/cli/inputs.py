"""Commands on a user's input files: validate, schema, init, compile."""

from __future__ import annotations

import json
import sys
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from tasp_cli.cli.app import Format, app, reply, say
from tasp_cli.cli.options import FormatOpt, ProblemArg
from tasp_cli.errors import InputError


@app.command()
def validate(
    files: Annotated[list[Path], typer.Argument(help="Manifest and problem YAML files.")],
    fmt: FormatOpt = Format.text,
) -> None:
    """Check manifests and problems; a problem validates its manifest too.

    Every error is printed as path:line:col: error: message. Exit 0 when all files are
    valid, 2 otherwise. With --format json, stdout holds one result document whose
    diagnostics list every {file, line, column, code, severity, message}.

    Example: tasp validate manifests/*.yaml problems/*.yaml
    """
    from tasp_cli.manifest.validate import validate_files

    rep = reply("validate", fmt)
    checked = []
    for res in validate_files(files):
        checked.append(res.to_json())
        rep.diagnostics += res.diagnostics
        if fmt is Format.text:
            for d in res.diagnostics:
                say(d.format())
            if res.ok:
                say(f"ok: {res.file}: {res.summary}")
    n = sum(d.severity == "error" for d in rep.diagnostics)
    n_warn = len(rep.diagnostics) - n
    rep.data = {"files": checked, "errors": n, "warnings": n_warn}
    rep.message = f"{len(files)} file(s) valid" + (f", {n_warn} warning(s)" if n_warn else "")
    if fmt is Format.text and (n or n_warn):
        say(f"{n} error{'s' if n != 1 else ''} found" if n else
            f"{n_warn} warning{'s' if n_warn != 1 else ''}")
    if n:
        raise InputError([])


class SchemaKind(StrEnum):
    manifest = "manifest"
    result = "result"
    batch = "batch"


@app.command()
def schema(
    out: Annotated[Path | None, typer.Option("-o", "--out", help="Write to this file instead "
                                             "of stdout.")] = None,
    kind: Annotated[SchemaKind, typer.Option("--kind", help="manifest (manifests and "
                                             "problems), result (--format json output) or "
                                             "batch (tasp batch specs).")]
    = SchemaKind.manifest,
    fmt: Annotated[Format, typer.Option("--format", help="text (the schema itself) or json "
                                        "(a result document holding it).")] = Format.text,
) -> None:
    """Print a JSON Schema: of manifests and problems, or of --format json results.

    stderr names the copy inside the installed package, for a modeline such as
    '# yaml-language-server: $schema=PATH' in your own files.

    Example: tasp schema -o docs/tasp.schema.json

    Example: tasp schema --kind batch -o docs/batch.schema.json
    """
    from tasp_cli.atomic import write_text_atomic
    from tasp_cli.data import schema_file, schema_text

    rep = reply("schema", fmt)
    text = schema_text(kind.value)
    packaged = schema_file(kind.value)
    rep.data = {"kind": kind.value, "packaged_file": str(packaged),
                "out": str(out) if out else None, "schema": json.loads(text)}
    rep.message = f"{kind.value} schema; packaged copy: {packaged}"
    if out is not None:
        write_text_atomic(out, text)
        say(f"wrote {out}")
    elif fmt is Format.text:
        sys.stdout.write(text)
    say(f"the packaged copy (for a $schema= modeline): {packaged}")


@app.command()
def init(
    directory: Annotated[Path, typer.Argument(help="The project folder to create (new or "
                                              "empty).")],
    fmt: Annotated[Format, typer.Option("--format", help="text or json (stdout).")]
    = Format.text,
) -> None:
    """Start a project: a small manifest, problem, robot and schema that work as written.

    The folder must be new or empty (nothing is overwritten). stdout: the folder's path.

    Example: tasp init demo && cd demo && tasp plan problem.yaml -o out && tasp simulate out
    """
    from tasp_cli.data import init_project

    rep = reply("init", fmt)
    files = init_project(directory)
    rep.data = {"directory": str(directory), "files": [str(f) for f in files]}
    rep.message = f"wrote {len(files)} files into {directory}"
    say(rep.message + f"; next: cd {directory} && tasp plan problem.yaml -o out "
        "&& tasp simulate out")
    if fmt is Format.text:
        sys.stdout.write(f"{directory}\n")


@app.command("compile")
def compile_(
    problem: ProblemArg,
    out: Annotated[Path, typer.Option("-o", "--out", help="Directory for domain.pddl and "
                                      "problem.pddl (created if missing).")],
    fmt: Annotated[Format, typer.Option("--format", help="text or json (stdout).")]
    = Format.text,
) -> None:
    """Compile a problem and its manifest to PDDL: DIR/domain.pddl and DIR/problem.pddl.

    The files are plain PDDL (typing, negative preconditions, each skill's cost: as its
    action cost) that Fast Downward and unified-planning's PDDLReader read. stdout: the
    two paths, one per line
    (json: {domain, problem, objects, actions}).

    Example: tasp compile problems/spot_erase_board.yaml -o build/spot
    """
    from tasp_cli.refine.taskplan import compile_problem

    rep = reply("compile", fmt)
    c = compile_problem(problem, out)
    rep.data = c.to_json()
    rep.message = f"compiled '{problem}': {c.objects} objects, {c.actions} action schemas"
    if fmt is Format.text:
        sys.stdout.write(f"{c.domain}\n{c.problem}\n")
        say(rep.message)
