"""Demonstrations from a LeRobot-style dataset: Parquet episodes with state columns.

A LeRobot dataset stores each episode as rows of a Parquet file (``data/chunk-*/
episode_*.parquet``), one row per frame, with a state vector column
(``observation.state``) and scalar columns. What the numbers mean is the dataset's
business, so a small mapping file says it (docs/demonstrations.md shows one):

.. code-block:: yaml

    tasp_lerobot: 1
    dataset: ../recordings/close_door      # folder, relative to this file
    skill: CloseDoor
    args: {door: d1, at: p_d1_b}
    state: observation.state               # the vector column indices refer to
    success: {column: next.success}        # or {value: true}, or {failed: [3, 7]}
    base: {x: 0, y: 1, yaw: 2}
    tips: {arm: {xyz: [3, 4, 5], quat: [6, 7, 8, 9]}}
    objects:
      d1: {pose: {xyz: [0.0, -0.45, 0.0]}, frames: {handle: {xyz: [10, 11, 12], rpy: [13, 14, 15]}}}

An entry is an index into ``state`` or the name of a scalar column; a fixed pose is
given as numbers under ``pose``. The first and last rows of an episode give its start
and end, every row its sweep. The mapping is validated like a manifest, with
file:line:column errors; a column or index the data lacks is reported at the entry.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, model_validator

from tasp_cli.demos.format import Demonstration
from tasp_cli.demos.io import pyarrow_modules
from tasp_cli.errors import Diagnostic, InputError
from tasp_cli.manifest.common import Ident, Strict, Vec3, rule

#: An index into the state vector, or the name of a scalar column.
Entry = int | str


class FixedPose(Strict):
    """A pose that does not change over the dataset (a wall-mounted board)."""

    xyz: Vec3 = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


class PoseMap(Strict):
    """Where a pose is in each row: ``xyz`` and ``quat`` (xyzw) or ``rpy`` entries, or a
    fixed ``pose``."""

    xyz: tuple[Entry, Entry, Entry] | None = None
    quat: tuple[Entry, Entry, Entry, Entry] | None = None
    rpy: tuple[Entry, Entry, Entry] | None = None
    pose: FixedPose | None = None

    @model_validator(mode="after")
    def _one(self) -> PoseMap:
        if self.pose is not None and (self.xyz or self.quat or self.rpy):
            raise rule("give a fixed 'pose' or entries (xyz with quat or rpy), not both",
                       "pose")
        if self.pose is None and self.xyz is None:
            raise rule("a pose needs 'xyz' entries (or a fixed 'pose')", "xyz")
        if self.quat is not None and self.rpy is not None:
            raise rule("give the orientation as 'quat' or 'rpy' entries, not both", "rpy")
        return self


class ObjectMap(PoseMap):
    frames: dict[Ident, PoseMap] = Field(default_factory=dict)
    model: str | None = Field(default=None, description="its static model (fixed)")
    held_by: str | None = Field(default=None, description="the group holding it (fixed)")


class BaseMap(Strict):
    x: Entry
    y: Entry
    yaw: Entry


class SuccessMap(Strict):
    """An episode's label: a boolean column (its last row), a value for all, or the
    failed episodes' indices."""

    column: str | None = None
    value: bool | None = None
    failed: list[int] | None = None

    @model_validator(mode="after")
    def _one(self) -> SuccessMap:
        if sum(v is not None for v in (self.column, self.value, self.failed)) != 1:
            raise rule("give exactly one of 'column', 'value' or 'failed'", "column")
        return self


class LeRobotMapping(Strict):
    tasp_lerobot: Literal[1]
    dataset: str = Field(default=".", description="the dataset folder, relative to this file")
    episodes: str = Field(default="data/**/*.parquet", description="episode files (glob)")
    skill: str
    args: dict[Ident, Ident]
    state: str = "observation.state"
    success: SuccessMap
    base: BaseMap | None = None
    tips: dict[Ident, PoseMap] = Field(default_factory=dict)
    objects: dict[Ident, ObjectMap] = Field(default_factory=dict)
    sweep: bool = True


class _Rows:
    """One episode's rows, read by mapping entries; a missing column or index raises a
    diagnostic located at the entry of the mapping that asked for it."""

    def __init__(self, table: dict[str, list[Any]], state: str, doc: Any, file: Path) -> None:
        self.t, self.state, self.doc, self.file = table, state, doc, file

    def value(self, entry: Entry, row: int, at: tuple[Any, ...]) -> float:
        if isinstance(entry, int):
            vec = self.t.get(self.state)
            if vec is None:
                raise self._err(("state",), f"no column '{self.state}'")
            if not 0 <= entry < len(vec[row]):
                raise self._err(at, f"index {entry} is outside the {len(vec[row])}-long "
                                f"'{self.state}' vector")
            return float(vec[row][entry])
        if entry not in self.t:
            from tasp_cli.errors import did_you_mean

            raise self._err(at, f"no column '{entry}'{did_you_mean(entry, self.t)}")
        return float(self.t[entry][row])

    def _err(self, at: tuple[Any, ...], msg: str) -> InputError:
        return InputError([Diagnostic(self.doc.location(at), "lerobot-column",
                                      f"{msg} in {self.file.name}")])

    def pose(self, m: PoseMap, row: int, at: tuple[Any, ...]) -> dict[str, Any]:
        if m.pose is not None:
            return {"xyz": m.pose.xyz, "quat": m.pose.quat}
        assert m.xyz is not None
        xyz = [self.value(e, row, (*at, "xyz", i)) for i, e in enumerate(m.xyz)]
        if m.quat is not None:
            quat = [self.value(e, row, (*at, "quat", i)) for i, e in enumerate(m.quat)]
        elif m.rpy is not None:
            from tasp_cli.world.transforms import rpy_to_quat

            rpy = [self.value(e, row, (*at, "rpy", i)) for i, e in enumerate(m.rpy)]
            quat = rpy_to_quat(rpy).tolist()
        else:
            quat = [0.0, 0.0, 0.0, 1.0]
        return {"xyz": xyz, "quat": quat}


def _state(m: LeRobotMapping, rows: _Rows, row: int) -> dict[str, Any]:
    out: dict[str, Any] = {"tips": [{"group": g, **rows.pose(pm, row, ("tips", g))}
                                    for g, pm in m.tips.items()]}
    if m.base is not None:
        out["base"] = [rows.value(getattr(m.base, k), row, ("base", k))
                       for k in ("x", "y", "yaw")]
    out["objects"] = [{"name": n, "model": om.model, "held_by": om.held_by,
                       "frames": [{"name": f, **rows.pose(fm, row, ("objects", n, "frames",
                                                                     f))}
                                  for f, fm in om.frames.items()],
                       **rows.pose(om, row, ("objects", n))} for n, om in m.objects.items()]
    return out


def _label(m: LeRobotMapping, rows: _Rows, episode: int) -> bool:
    s = m.success
    if s.value is not None:
        return s.value
    if s.failed is not None:
        return episode not in s.failed
    assert s.column is not None
    return bool(rows.value(s.column, len(rows.t[next(iter(rows.t))]) - 1,
                           ("success", "column")))


def read_lerobot(path: str | Path) -> list[Demonstration]:
    """The demonstrations a mapping file describes (one per episode)."""
    from tasp_cli.manifest.diagnose import diagnostics
    from tasp_cli.manifest.yamlio import load

    doc = load(path)
    try:
        m = LeRobotMapping.model_validate(doc.data)
    except ValidationError as exc:
        raise InputError(diagnostics(exc, LeRobotMapping, doc)) from None
    root = (doc.path.parent / m.dataset)
    files = sorted(root.glob(m.episodes))
    if not files:
        raise InputError([Diagnostic(doc.location(("episodes",)), "file-not-found",
                                     f"no episode files match '{m.episodes}' in {root}")])
    _, pq = pyarrow_modules()
    out: list[Demonstration] = []
    for k, f in enumerate(files):
        table = pq.read_table(f).to_pydict()
        episodes = table.get("episode_index") or [k] * len(next(iter(table.values()), []))
        for ep in sorted(set(episodes)):
            idx = [i for i, e in enumerate(episodes) if e == ep]
            rows = _Rows({c: [v[i] for i in idx] for c, v in table.items()}, m.state, doc, f)
            out.append(_episode(m, rows, int(ep), f))
    return out


def _episode(m: LeRobotMapping, rows: _Rows, ep: int, f: Path) -> Demonstration:
    n = len(next(iter(rows.t.values())))
    ts = rows.t.get("timestamp")
    sweep = []
    if m.sweep:
        for r in range(n):
            t = float(ts[r] - ts[0]) if ts else r / 30.0
            tips = [{"group": g, **rows.pose(pm, r, ("tips", g))} for g, pm in m.tips.items()]
            sweep.append({"t": round(t, 4), "tips": tips})
    return Demonstration.model_validate({
        "skill": m.skill, "args": m.args, "success": _label(m, rows, ep),
        "start": _state(m, rows, 0), "end": _state(m, rows, n - 1), "sweep": sweep,
        "source": {"dataset": f.name, "episode": ep}})

