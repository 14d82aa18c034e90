"""Text renderings of command results on stderr (the data itself is the JSON document).

Why apart from the commands: a command stays options -> request -> library call; what
a person reads at the terminal is shaped here, from the same typed report the JSON
document is made of.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from tasp_cli.cli.app import say

if TYPE_CHECKING:
    from tasp_cli.simulate.report import RunReport


def simulation(report: RunReport, *, debug: bool, record: Path | None,
               record_demos: Path | None) -> None:
    """A line per step, a line per goal literal, what was recorded, and the summary."""
    for st in report.steps:
        mark = "ok" if st.ok else st.status
        extra = f" [re-planned: {', '.join(st.replanned)}]" if st.replanned else ""
        say(f"  {st.index + 1:>2}. {st.skill}({', '.join(st.args)}): {mark}"
            f"{extra}{' - ' + st.reason if st.reason else ''}")
        if st.traceback and debug:   # skill code raised (skills/boundary.py)
            say(st.traceback.rstrip())
    for lit, ok in report.goal.items():
        say(f"  goal {lit}: {'holds' if ok else 'does not hold'}")
    if record_demos is not None:
        say(f"  recorded {report.demos} demonstration(s) in {record_demos}")
    for path in report.records[-1:]:
        say(f"  recorded {len(report.records)} files in {record} ({path})")
    if report.success:  # a failure is reported once, as the error
        say(f"simulate: {report.summary()} ({report.wall_s:.1f} s)")
