"""Helpers for the refinement tests: planning a problem into a bundle, and the renamed
copy of the Spot problem (every object, place and room renamed)."""

from __future__ import annotations

import re
from pathlib import Path

from tasp_cli.refine.run import PlanReport, PlanRequest, run
from tasp_cli.refine.settings import RefineSettings

ROOT = Path(__file__).parents[2]
PROBLEMS = ROOT / "problems"


def plan(problem: Path, out: Path, **settings: object) -> PlanReport:
    return run(PlanRequest(problem=problem, out=out, settings=RefineSettings(**settings)))
#: every object, place and room of the Spot problem, renamed
RENAMES = {"d1": "portal", "c1": "dresser", "e1": "felt", "f1": "filer", "b1": "slate",
           "room_a": "west_hall", "room_b": "east_hall", "p_start": "dock",
           "p_c1": "at_dresser", "p_d1_a": "portal_west", "p_d1_b": "portal_east",
           "p_f1": "at_filer", "p_b1": "at_slate", "floor": "ground"}


def renamed_spot(tmp: Path) -> Path:
    """The Spot problem with every name changed (paths made absolute so it can live
    anywhere): the planner must not depend on names."""
    text = (PROBLEMS / "spot_erase_board.yaml").read_text()
    for old, new in RENAMES.items():
        text = re.sub(rf"\b{re.escape(old)}\b", new, text)
    text = re.sub(r"^name: .*$", "name: spot_renamed", text, flags=re.M)
    text = text.replace("../manifests/", f"{ROOT}/manifests/")
    text = text.replace("../robots/", f"{ROOT}/robots/")
    out = tmp / "spot_renamed.yaml"
    out.write_text(text)
    return out
