"""Demonstration files: JSONL and Parquet round trips, located errors, LeRobot mappings."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from demo_helpers import demos

from tasp_cli.demos.io import read_demos, write_demos
from tasp_cli.errors import InputError


@pytest.mark.parametrize("suffix", [".jsonl", ".parquet"])
def test_round_trip_and_append(tmp_path: Path, suffix: str) -> None:
    data = demos(5, 2)
    path = tmp_path / f"d{suffix}"
    assert write_demos(path, data[:4]) == 4
    assert write_demos(path, data[4:]) == 7          # appended
    assert read_demos(path) == data
    raw = path.read_bytes()
    write_demos(path, data, append=False)
    assert path.read_bytes() == raw                   # same records, same bytes


def test_a_bad_record_is_reported_at_its_line(tmp_path: Path) -> None:
    path = tmp_path / "d.jsonl"
    write_demos(path, demos(2, 0))
    lines = path.read_text().splitlines()
    bad = json.loads(lines[1])
    bad["succes"] = bad.pop("success")
    path.write_text("\n".join([lines[0], json.dumps(bad), "{not json"]) + "\n")
    with pytest.raises(InputError) as exc:
        read_demos(path)
    text = str(exc.value)
    assert f"{path}:3:" in text and "not a JSON record" in text
    # the JSON error is reported first; with it fixed, the schema error shows its line
    path.write_text("\n".join([lines[0], json.dumps(bad)]) + "\n")
    with pytest.raises(InputError) as exc:
        read_demos(path)
    text = str(exc.value)
    assert f"{path}:2:1" in text and "success" in text and "succes" in text


def test_unknown_suffix_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"written to \.jsonl, \.parquet files, not .\.csv."):
        write_demos(tmp_path / "d.csv", demos(1, 0))
    with pytest.raises(InputError, match="no such demonstration file"):
        read_demos(tmp_path / "missing.jsonl")


def test_jsonl_append_is_the_files_joined(tmp_path: Path) -> None:
    """Appending adds the new lines only: a recording appended run by run is the same
    bytes as the runs recorded apart and joined (what benchmarks/learn_envelope.py's
    --jobs relies on), and the count covers the old records without reading them."""
    data = demos(4, 3)
    whole, a, b = tmp_path / "whole.jsonl", tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    assert write_demos(whole, data[:3]) == 3
    assert write_demos(whole, data[3:]) == 7
    write_demos(a, data[:3])
    write_demos(b, data[3:])
    assert whole.read_bytes() == a.read_bytes() + b.read_bytes()
    assert read_demos(whole) == data


def test_append_refuses_an_unterminated_last_record(tmp_path: Path) -> None:
    path = tmp_path / "d.jsonl"
    write_demos(path, demos(2, 0))
    raw = path.read_bytes()
    path.write_bytes(raw[:-40])                       # cut mid-record
    with pytest.raises(InputError, match="unterminated"):
        write_demos(path, demos(1, 0))
    assert path.read_bytes() == raw[:-40]             # left as it was
