"""``tasp export``: a plan bundle as the messages robots and viewers take.

- ``timeline``: the bundle as controller commands on one clock (the mapping, decided
  once for every exporter); plain Python and numpy;
- ``ros2``: a ROS 2 bag (MCAP storage) of JointTrajectory, Path and step messages and a
  YAML of them per step (rosbags);
- ``foxglove``: an MCAP of joint states, the scene and the step boundaries (mcap).

The writers' libraries are the ``ros`` extra (``pip install 'tasp[ros]'``); without
them the command exits 2 saying so, before reading anything.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from tasp_cli.errors import Diagnostic, InputError, Location, UsageError

Target = Literal["ros2", "foxglove"]
NEEDS: dict[str, tuple[str, ...]] = {"ros2": ("rosbags",), "foxglove": ("rosbags", "mcap")}
INSTALL = "pip install 'tasp[ros]'"


@dataclass
class ExportResult:
    to: str
    out: Path
    files: list[str]
    messages: int
    topics: list[str]
    steps: int
    duration_s: float

    def to_json(self) -> dict[str, Any]:
        return {"to": self.to, "out": str(self.out), "files": self.files,
                "messages": self.messages, "topics": self.topics, "steps": self.steps,
                "duration_s": round(self.duration_s, 6)}


def missing(to: str) -> list[str]:
    """The modules ``to`` needs that cannot be imported."""
    out = []
    for m in NEEDS[to]:
        try:
            found = importlib.util.find_spec(m) is not None
        except ValueError:       # in sys.modules as None: imports of it are blocked
            found = False
        if not found:
            out.append(m)
    return out


def export(bundle: str | Path, to: str, out: str | Path) -> ExportResult:
    """Read the bundle (verified), build its timeline, write ``to``'s files in ``out``
    (absent or an empty folder; written in a temporary folder beside it, then renamed)."""
    if to not in NEEDS:
        raise UsageError(f"unknown export target '{to}': choose ros2 or foxglove")
    lacking = missing(to)
    if lacking:
        raise UsageError(f"--to {to} needs {', '.join(lacking)}, not installed: run "
                         f"{INSTALL}")
    from tasp_cli.bundle.reader import read_bundle
    from tasp_cli.export.timeline import build

    out = Path(out)
    _check_out(out)
    b = read_bundle(bundle)
    lp = _load_inputs(b)
    tl = build(b, lp)
    tmp = out.with_name(f".{out.name}.tasp-export-tmp")
    _remove(tmp)
    tmp.mkdir(parents=True)
    try:
        if to == "ros2":
            from tasp_cli.export import ros2

            info = ros2.write(tl, tmp)
        else:
            from tasp_cli.export import foxglove

            info = foxglove.write(tl, b, lp, tmp)
        if out.exists():
            out.rmdir()
        tmp.rename(out)
    except BaseException:
        _remove(tmp)
        raise
    end = max((c.end_s for c in tl.commands), default=0.0)
    return ExportResult(to, out, info["files"], info["messages"], info["topics"],
                        len(tl.steps), end)


def _check_out(out: Path) -> None:
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise InputError([Diagnostic(Location(str(out)), "export-target",
                                     "the output must be a folder (absent or empty)")])
    if out.is_dir() and any(out.iterdir()):
        raise InputError([Diagnostic(Location(str(out)), "export-target",
                                     "the output folder is not empty: choose an empty "
                                     "or absent one (nothing is overwritten)")])


def _remove(path: Path) -> None:
    import shutil

    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)


def _load_inputs(b: Any) -> Any:
    """The bundle's problem, loaded confined to it, its references checked."""
    from tasp_cli.manifest.references import load_confined

    lp, refs = load_confined(b.path(b.input_path("problem")), b.root,
                             [st.implementation.params for st in b.plan.steps])
    b.check_references(refs)
    return lp
