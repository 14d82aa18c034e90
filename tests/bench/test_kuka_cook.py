"""The kuka_cook benchmark problem (issue 7): it validates, plans to the expected six
skills with the final motion home, simulates with the goal holding, and plans the same
bytes for the same seed. Real Fast Downward, OMPL and PyBullet throughout; one plan per
module, about half a second.

Also: the shipped iiwa-with-gripper URDF is pybullet_data's iiwa, link frame for link
frame, and the station routine behind Clean and Cook really depends on where the food
rests (a tampered bundle that cleans on the stove, or cooks without cleaning, fails).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import bundles
import numpy as np
import pybullet_data
import pytest

from tasp_cli.cli import _run
from tasp_cli.refine.run import PlanReport, PlanRequest, run
from tasp_cli.refine.settings import RefineSettings
from tasp_cli.simulate.report import RunReport
from tasp_cli.simulate.run import simulate
from tasp_cli.simulate.settings import SimulateRequest
from tasp_cli.world._pb import p

ROOT = Path(__file__).resolve().parents[2]
PROBLEM = ROOT / "problems" / "bench" / "kuka_cook.yaml"
MANIFEST = ROOT / "manifests" / "bench" / "kuka_cook.yaml"
URDF = ROOT / "robots" / "kuka_iiwa_gripper.urdf"
KUKA_SOURCE = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"
EXPECTED = [("Pick", ["celery", "floor"]), ("Place", ["celery", "sink"]),
            ("Clean", ["celery", "sink"]), ("Pick", ["celery", "sink"]),
            ("Place", ["celery", "stove"]), ("Cook", ["celery", "stove"])]
ARM = [f"j{k}" for k in range(1, 8)]


def plan(out: Path, seed: int = 0) -> PlanReport:
    return run(PlanRequest(problem=PROBLEM, out=out, settings=RefineSettings(seed=seed)))


@pytest.fixture(scope="module")
def bundle(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return plan(tmp_path_factory.mktemp("kuka_cook") / "kc").bundle


def steps(bundle: Path) -> list[dict[str, Any]]:
    return list(json.loads((bundle / "plan.json").read_text())["steps"])


def run_sim(bundle: Path) -> RunReport:
    return simulate(SimulateRequest(bundle=bundle))


def edit_plan(src: Path, dst: Path, change: Any) -> Path:
    """A copy of the bundle with plan.json changed by ``change`` and re-hashed, so what
    the simulation checks is the content, not the hash."""
    import shutil

    shutil.copytree(src, dst)
    bundles.edit_plan(dst, change)
    return dst


def test_problem_validates(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["validate", str(PROBLEM)]) == 0
    assert "ok: " in capsys.readouterr().err


@pytest.mark.parametrize("path", [PROBLEM, MANIFEST], ids=lambda p: p.parent.parent.name)
def test_files_satisfy_the_schema_their_modeline_names(path: Path) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    from tasp_cli.manifest.schema import json_schema
    from tasp_cli.manifest.yamlio import load

    assert path.read_text().splitlines()[0] == \
        "# yaml-language-server: $schema=../../docs/tasp.schema.json"
    assert (path.parent / "../../docs/tasp.schema.json").is_file()
    validator = jsonschema.Draft202012Validator(json_schema())
    assert [e.message for e in validator.iter_errors(load(path).data)] == []


def test_robot_is_the_pybullet_data_iiwa() -> None:
    """Link frames 1..7 of the shipped URDF equal those of pybullet_data's model at the
    same joint values; the tip is 12 cm along the flange's +z."""
    cid = p.connect(p.DIRECT)
    try:
        ours = p.loadURDF(str(URDF), useFixedBase=True, physicsClientId=cid)
        ref = p.loadURDF(str(KUKA_SOURCE), useFixedBase=True, physicsClientId=cid)
        names = {p.getJointInfo(ours, i, physicsClientId=cid)[1].decode(): i
                 for i in range(p.getNumJoints(ours, physicsClientId=cid))}
        links = {p.getJointInfo(ours, i, physicsClientId=cid)[12].decode(): i
                 for i in range(p.getNumJoints(ours, physicsClientId=cid))}
        lo = np.array([p.getJointInfo(ref, k, physicsClientId=cid)[8] for k in range(7)])
        hi = np.array([p.getJointInfo(ref, k, physicsClientId=cid)[9] for k in range(7)])
        for q in np.random.default_rng(5).uniform(lo, hi, size=(5, 7)):
            for k in range(7):
                p.resetJointState(ours, names[ARM[k]], q[k], physicsClientId=cid)
                p.resetJointState(ref, k, q[k], physicsClientId=cid)
            for k in range(7):
                want = p.getLinkState(ref, k, computeForwardKinematics=True, physicsClientId=cid)
                got = p.getLinkState(ours, links[f"link_{k + 1}"], computeForwardKinematics=True,
                                     physicsClientId=cid)
                assert got[4] == pytest.approx(want[4], abs=1e-6)
                assert got[5] == pytest.approx(want[5], abs=1e-6) or \
                    got[5] == pytest.approx([-v for v in want[5]], abs=1e-6)
            flange = p.getLinkState(ours, links["link_7"], computeForwardKinematics=True,
                                    physicsClientId=cid)
            tip = p.getLinkState(ours, links["tip"], computeForwardKinematics=True,
                                 physicsClientId=cid)
            local, _ = p.multiplyTransforms(*p.invertTransform(flange[4], flange[5]),
                                            tip[4], tip[5])
            assert local == pytest.approx((0.0, 0.0, 0.12), abs=1e-6)
    finally:
        p.disconnect(cid)


def test_plans_six_skills_then_home(bundle: Path) -> None:
    plan_steps = steps(bundle)
    assert [(s["skill"], s["args"]) for s in plan_steps] == EXPECTED
    # the manipulation steps move the arm in and out; Clean and Cook do not move it
    for s in plan_steps:
        kinds = [seg["kind"] for seg in s["segments"]]
        if s["skill"] in ("Pick", "Place"):
            assert kinds[0] == "head" and "skill" in kinds and kinds[-1] == "tail"
    first = plan_steps[0]["segments"][0]["points"][0]["positions"]
    assert first == pytest.approx([0.0] * 7)
    # the final motion home: the last step ends with a tail at the all-zero configuration
    last = plan_steps[-1]["segments"][-1]
    assert last["kind"] == "tail" and last["joint_names"] == ARM
    assert last["points"][-1]["positions"] == pytest.approx([0.0] * 7, abs=1e-9)
    assert last["points"][0]["positions"] != pytest.approx([0.0] * 7, abs=1e-3)


def test_bundle_simulates_with_the_goal_holding(bundle: Path) -> None:
    report = run_sim(bundle)
    assert report.success, report.summary()
    assert report.goal == {"cooked(celery)": True}
    assert [s.skill for s in report.steps] == [s for s, _ in EXPECTED]


def test_same_seed_same_plan_bytes(bundle: Path, tmp_path: Path) -> None:
    again = plan(tmp_path / "again").bundle
    assert (again / "plan.json").read_bytes() == (bundle / "plan.json").read_bytes()


def test_cleaning_on_the_stove_fails(bundle: Path, tmp_path: Path) -> None:
    """The sink's routine works only on food resting on its station: Clean told that the
    stove is the sink finds no celery there."""
    def clean_on_stove(data: dict[str, Any]) -> None:
        data["steps"][2]["args"] = ["celery", "stove"]

    report = run_sim(edit_plan(bundle, tmp_path / "b", clean_on_stove))
    failed = report.failed
    assert failed is not None and failed.skill == "Clean"
    assert "does not rest on stove" in failed.reason


def test_cooking_without_cleaning_fails(bundle: Path, tmp_path: Path) -> None:
    """cleaned(celery) is decided by a classifier from what the routines did, not
    assumed: without the Clean step, Cook's precondition does not hold."""
    def drop_clean(data: dict[str, Any]) -> None:
        del data["steps"][2]
        for i, s in enumerate(data["steps"]):
            s["index"] = i

    report = run_sim(edit_plan(bundle, tmp_path / "b", drop_clean))
    failed = report.failed
    assert failed is not None and failed.skill == "Cook"
    assert failed.status == "precondition_failure"
    assert "cleaned(celery)" in failed.reason
