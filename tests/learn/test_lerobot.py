"""LeRobot-style Parquet episodes read through a mapping file (real pyarrow files)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tasp_cli.demos.io import read_demos
from tasp_cli.errors import InputError
from tasp_cli.manifest.files import display_path

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

MAPPING = """\
tasp_lerobot: 1
dataset: ds
skill: Push
args: {box: b1, at: p1}
success: {column: next.success}
base: {x: 7, y: 8, yaw: 9}
tips:
  arm: {xyz: [0, 1, 2], quat: [3, 4, 5, 6]}
objects:
  b1: {pose: {xyz: [1.0, 2.0, 0.0]}, frames: {top: {xyz: [10, 11, 12]}}}
"""


def _episodes(root: Path, n: int = 3, rows: int = 5) -> None:
    folder = root / "ds" / "data" / "chunk-000"
    folder.mkdir(parents=True)
    for ep in range(n):
        state, ts, success = [], [], []
        for r in range(rows):
            x = 0.1 * ep + 0.01 * r
            state.append([x, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0, -1.0, 2.0, 0.5, 1.0, 2.2, 0.6])
            ts.append(r / 10)
            success.append(ep != 1 and r == rows - 1)
        table = pa.table({"observation.state": state, "timestamp": ts,
                          "episode_index": [ep] * rows, "next.success": success})
        pq.write_table(table, folder / f"episode_{ep:06d}.parquet")


def test_episodes_become_demonstrations(tmp_path: Path) -> None:
    _episodes(tmp_path)
    (tmp_path / "push.yaml").write_text(MAPPING)
    got = read_demos(tmp_path / "push.yaml")
    assert [d.success for d in got] == [True, False, True]
    d = got[2]
    assert d.skill == "Push" and d.args == {"box": "b1", "at": "p1"}
    assert d.start.tips[0].xyz == pytest.approx((0.2, 0.2, 0.3))
    assert d.end.tips[0].xyz == pytest.approx((0.24, 0.2, 0.3))
    assert d.start.base == pytest.approx((-1.0, 2.0, 0.5))
    b1 = d.start.object("b1")
    assert b1 is not None and b1.xyz == (1.0, 2.0, 0.0)
    assert b1.frame("top") is not None and b1.frame("top").xyz == pytest.approx((1.0, 2.2, 0.6))
    assert len(d.sweep) == 5 and d.sweep[-1].t == pytest.approx(0.4)


def test_mapping_errors_point_into_the_mapping(tmp_path: Path) -> None:
    _episodes(tmp_path)
    path = tmp_path / "push.yaml"
    path.write_text(MAPPING.replace("arm: {xyz: [0, 1, 2]", "arm: {xyz: [0, 1, 42]"))
    with pytest.raises(InputError) as exc:
        read_demos(path)
    msg = str(exc.value)
    assert f"{display_path(path)}:8:" in msg and "index 42 is outside the 13-long" in msg
    path.write_text(MAPPING.replace("success: {column: next.success}",
                                    "succes: {column: next.success}"))
    with pytest.raises(InputError) as exc:
        read_demos(path)
    assert f"{display_path(path)}:5:1" in str(exc.value) and "success" in str(exc.value)
    path.write_text(MAPPING.replace("column: next.success", "column: next.sucess"))
    with pytest.raises(InputError) as exc:
        read_demos(path)
    assert "no column 'next.sucess' (did you mean 'next.success'?)" in str(exc.value)
