"""The bundle writer is atomic and the reader refuses tampered or escaping bundles."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from tasp_cli.bundle import writer
from tasp_cli.bundle.format import (
    BundleInfo,
    Implementation,
    Plan,
    Segment,
    Step,
    TrajectoryPoint,
)
from tasp_cli.bundle.reader import read_bundle
from tasp_cli.errors import InputError


def _plan(seed: int = 7) -> Plan:
    seg = Segment(kind="head", joint_names=["j1", "j2"],
                  points=[TrajectoryPoint(positions=[0.0, 0.0], velocities=[0.0, 0.0],
                                          accelerations=[0.0, 0.0], time_from_start=0.0),
                          TrajectoryPoint(positions=[0.5, -0.25], velocities=[0.0, 0.0],
                                          accelerations=[0.0, 0.0], time_from_start=1.25)])
    step = Step(index=0, skill="Pick", args=["e1", "c1"],
                implementation=Implementation.model_validate({"class": "motion_planned",
                                                              "sim": "pkg.mod:fn"}),
                initiation={"j1": 0.5, "j2": -0.25}, termination={"j1": 0.5, "j2": -0.25},
                segments=[seg])
    return Plan(problem="demo", robot="arm", seed=seed, steps=[step])


def _info() -> BundleInfo:
    return BundleInfo(tasp_version="0.1.0", problem="demo", status="solved", seed=7,
                      statistics={"wall_s": 0.5})


def _write(tmp_path: Path, name: str = "out") -> Path:
    return writer.write_bundle(tmp_path / name, _info(), _plan(),
                               {"domain.pddl": b"(define (domain d))\n",
                                "inputs/problem.yaml": b"tasp: 1\n"})


def test_round_trip_and_hashes(tmp_path: Path) -> None:
    out = _write(tmp_path)
    b = read_bundle(out)
    assert b.plan == _plan()
    assert set(b.info.files) == {"plan.json", "domain.pddl", "inputs/problem.yaml"}
    assert b.read_bytes("domain.pddl").startswith(b"(define")
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no temporary left behind


def test_plan_json_is_byte_identical_for_same_plan(tmp_path: Path) -> None:
    a = _write(tmp_path, "a") / "plan.json"
    b = _write(tmp_path, "b") / "plan.json"
    assert a.read_bytes() == b.read_bytes()


def test_edited_file_is_detected(tmp_path: Path) -> None:
    out = _write(tmp_path)
    data = json.loads((out / "plan.json").read_text())
    data["steps"][0]["segments"][0]["points"][1]["positions"] = [3.0, 3.0]
    (out / "plan.json").write_text(json.dumps(data))
    with pytest.raises(InputError) as exc:
        read_bundle(out)
    assert exc.value.diagnostics[0].code == "bundle-modified"
    assert "plan.json" in str(exc.value)


def test_missing_and_corrupt_files(tmp_path: Path) -> None:
    out = _write(tmp_path)
    (out / "domain.pddl").unlink()
    with pytest.raises(InputError) as exc:
        read_bundle(out)
    assert exc.value.diagnostics[0].code == "bundle-incomplete"
    (out / "bundle.json").write_text("{not json")
    with pytest.raises(InputError) as exc:
        read_bundle(out)
    assert exc.value.diagnostics[0].code == "bundle-corrupt"


def test_not_a_bundle(tmp_path: Path) -> None:
    with pytest.raises(InputError) as exc:
        read_bundle(tmp_path)
    assert exc.value.diagnostics[0].code == "not-a-bundle"
    with pytest.raises(InputError) as exc:
        read_bundle(tmp_path / "nope")
    assert exc.value.diagnostics[0].code == "file-not-found"


def test_paths_never_leave_the_bundle(tmp_path: Path) -> None:
    out = _write(tmp_path)
    secret = tmp_path / "secret.txt"
    secret.write_text("outside")
    info = json.loads((out / "bundle.json").read_text())
    info["files"]["../secret.txt"] = writer.sha256(b"outside")
    (out / "bundle.json").write_text(json.dumps(info))
    with pytest.raises(InputError) as exc:
        read_bundle(out)
    assert exc.value.diagnostics[0].code == "bundle-path"
    # a symlink inside the bundle is refused too
    out2 = _write(tmp_path, "two")
    (out2 / "domain.pddl").unlink()
    os.symlink(secret, out2 / "domain.pddl")
    with pytest.raises(InputError) as exc:
        read_bundle(out2)
    assert exc.value.diagnostics[0].code == "bundle-path"


def test_writer_refuses_escaping_names(tmp_path: Path) -> None:
    with pytest.raises(ValueError):
        writer.write_bundle(tmp_path / "x", _info(), _plan(), {"../evil": b""})
    assert not (tmp_path / "x").exists()
    assert list(tmp_path.iterdir()) == []


def test_interrupted_write_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def boom(*_a: object, **_k: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(writer, "_replace_dir", boom)
    with pytest.raises(KeyboardInterrupt):
        _write(tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_replaces_an_existing_bundle_but_not_other_directories(tmp_path: Path) -> None:
    _write(tmp_path)
    writer.write_bundle(tmp_path / "out", _info(), _plan(seed=9), {})
    assert read_bundle(tmp_path / "out").plan.seed == 9
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.tex").write_text("...")
    with pytest.raises(InputError, match="not a tasp bundle"):
        writer.write_bundle(precious, _info(), _plan(), {})
    assert (precious / "thesis.tex").exists()
