"""``tasp learn-envelope``: a skill's kinematic envelope fitted from demonstrations."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from tasp_cli.cli.app import Format, app, reply, say
from tasp_cli.cli.options import FormatOpt


@app.command("learn-envelope")
def learn_envelope_(
    demos: Annotated[list[Path], typer.Argument(help="Demonstration files (.jsonl or "
                                                ".parquet): docs/demonstrations.md.")],
    manifest: Annotated[Path, typer.Option("--manifest", "-m", help="The manifest that "
                                           "declares the skill.")],
    skill: Annotated[str, typer.Option("--skill", help="The skill whose envelope to learn.")],
    out: Annotated[Path | None, typer.Option("-o", "--out", metavar="SNIPPET.yaml",
                                             help="Write the envelope snippet here "
                                             "(default: stdout).")] = None,
    merge: Annotated[bool, typer.Option("--merge", help="Replace the skill's envelope in "
                                        "the manifest in place (other lines and comments "
                                        "are kept).")] = False,
    coverage: Annotated[float, typer.Option("--coverage", min=0.5, max=1.0, help="Share of "
                                            "successful starts the initiation holds.")]
    = 0.95,
    termination_coverage: Annotated[float, typer.Option(
        "--termination-coverage", min=0.5, max=1.0, help="Share of successful ends the "
        "termination tolerance holds.")] = 0.99,
    holdout: Annotated[float, typer.Option("--holdout", min=0.0, max=0.5, help="Share of "
                                           "demonstrations held out to measure the fit.")]
    = 0.2,
    sweep_margin: Annotated[float, typer.Option("--sweep-margin", min=0.0, metavar="M",
                                                help="Padding around the swept points, m.")]
    = 0.01,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the held-out split.")] = 0,
    fmt: FormatOpt = Format.text,
) -> None:
    """Learn a skill's kinematic envelope from demonstrations of it.

    Fits, from the successful runs, the initiation (base region and tip target relative
    to the frames the skill's parameters name, tolerances holding --coverage of the
    successes, shrunk where failures concentrate), the termination given the
    initiation and a sweep box, and writes them as an 'envelope:' block in the manifest
    language, with the figures of the fit as comments; the block is validated against
    the manifest first. stdout: the snippet (without -o or --merge), or the report as
    JSON with --format json. Exit 0, or 2 for bad input (unknown skill, no
    demonstrations or no successful one, arguments that are not the skill's).

    Example: tasp learn-envelope demos.jsonl -m manifests/spot.yaml --skill Erase -o erase.yaml
    """
    from tasp_cli.learn.learner import LearnSettings
    from tasp_cli.learn.run import LearnRequest, learn_envelope

    rep = reply("learn-envelope", fmt)
    settings = LearnSettings(coverage=coverage, termination_coverage=termination_coverage,
                             holdout=holdout, sweep_margin=sweep_margin, seed=seed)
    report = learn_envelope(LearnRequest(demos=demos, manifest=manifest, skill=skill,
                                         out=out, merge=merge, settings=settings))
    ho = report.learned.held_out.to_json()
    say(f"learned {skill} from {report.learned.demos} demonstrations; held out: "
        f"{ho['successes_inside']} of successes inside, {ho['failures_outside']} "
        "of failures outside")
    for path in report.written:
        say(f"  wrote {path}")
    rep.data = report.to_json()
    rep.message = f"learned {skill} from {report.learned.demos} demonstrations"
    if fmt is Format.text and not report.written:
        sys.stdout.write(report.snippet)
