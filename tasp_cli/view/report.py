"""A ``tasp simulate --format json`` report, read to mark each step's outcome in the view.

Why checked against the bundle: a report of another plan would paint the wrong step red,
so each of its steps must name the bundle's skill and arguments at the same position;
anything else is an input error (exit 2) naming the report.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from tasp_cli.bundle.format import Plan
from tasp_cli.errors import Diagnostic, InputError, Location

MAX_REPORT_BYTES = 64 * 1024 * 1024


def _bad(path: Path, message: str) -> InputError:
    return InputError([Diagnostic(Location(str(path)), "bad-report", message)])


def read_report(path: Path, plan: Plan) -> dict[str, Any]:
    """{"status", "failed_step" (1-based or None), "steps": [{status, reason}]} per step."""
    try:
        if path.stat().st_size > MAX_REPORT_BYTES:
            raise _bad(path, f"the report is larger than {MAX_REPORT_BYTES >> 20} MiB")
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise _bad(path, "no such file") from None
    except OSError as exc:
        raise _bad(path, f"cannot read the report: {exc.strerror}") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _bad(path, f"not JSON: {exc}") from None
    if not isinstance(doc, dict) or doc.get("command") != "simulate":
        raise _bad(path, "not a `tasp simulate --format json` result document "
                   "(its \"command\" is not \"simulate\")")
    data = doc.get("data")
    if not isinstance(data, dict) or not isinstance(data.get("steps"), list):
        raise _bad(path, "the report has no data.steps (the simulation did not start)")
    steps = data["steps"]
    if len(steps) > len(plan.steps):
        raise _bad(path, f"the report has {len(steps)} steps, the bundle's plan "
                   f"{len(plan.steps)}: a report of another plan")
    out = []
    for i, (rs, st) in enumerate(zip(steps, plan.steps, strict=False)):
        if not isinstance(rs, dict) or rs.get("skill") != st.skill or \
                list(rs.get("args") or []) != list(st.args):
            raise _bad(path, f"step {i + 1} of the report is not the bundle's step "
                       f"{i + 1}, {st.skill}({', '.join(st.args)}): a report of "
                       "another plan")
        out.append({"status": str(rs.get("status", "")), "reason": str(rs.get("reason", ""))})
    failed = data.get("failed_step")
    if failed is not None and (not isinstance(failed, int) or not 1 <= failed <= len(out)):
        raise _bad(path, f"failed_step {failed!r} is not a step of the report")
    return {"status": str(data.get("status", doc.get("status", ""))), "failed_step": failed,
            "message": str(doc.get("message", "")), "steps": out}
