"""Warnings about places' nominal base poses (issue 11, item 6).

`tasp validate` warns (exit 0, severity "warning") when a place's nominal base pose
collides with fixed geometry or is out of the arm's reach from every target of an
object it is listed near; `tasp plan` says on stderr and in plan.json when a step
stopped elsewhere than its place's nominal pose. Variants of atrium_high_sign written
to a temporary folder; real PyBullet (and, for the plan, Fast Downward and OMPL).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from refine_helpers import PROBLEMS, ROOT

from tasp_cli.cli import _run


def _variant(tmp: Path, name: str, *subs: tuple[str, str]) -> Path:
    text = (PROBLEMS / "atrium_high_sign.yaml").read_text()
    text = text.replace("../manifests/", f"{ROOT}/manifests/")
    for old, new in subs:
        assert old in text, old
        text = text.replace(old, new)
    out = tmp / f"{name}.yaml"
    out.write_text(text)
    return out


#: a crate standing where the place at the side table puts the base
CRATE = ("  side_table:\n", "  crate: {shape: {box: [0.6, 0.6, 0.5], xyz: [0.0, 0.0, 0.25]},\n"
         "          pose: {xyz: [0.4, -1.0, 0.0]}}\n  side_table:\n")
#: the sign lowered to 1 m, within reach of the base region in front of it
LOW = ("pose: {xyz: [0.5, 1.99, 3.0]", "pose: {xyz: [0.5, 1.99, 1.0]")


def test_validate_warns_about_places(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                     ) -> None:
    prob = _variant(tmp_path, "warned", CRATE, ("at_table: {base: [-1.3, -1.4, 3.1416]",
                                                "at_table: {base: [0.4, -1.0, 3.1416]"))
    assert _run(["validate", str(prob), "--format", "json"]) == 0
    out, err = capsys.readouterr()
    diags = json.loads(out)["diagnostics"]
    assert {d["severity"] for d in diags} == {"warning"}
    # the moved place collides with the crate and is now far from its table; the sign
    # is out of reach from its place
    assert sorted((d["code"], d["message"].split("'")[1]) for d in diags) == [
        ("base-collides", "at_table"), ("near-out-of-reach", "at_sign"),
        ("near-out-of-reach", "at_table")]
    collides = next(d for d in diags if d["code"] == "base-collides")
    assert "crate" in collides["message"]
    assert collides["line"] == prob.read_text().splitlines().index(
        "  at_table: {base: [0.4, -1.0, 3.1416], near: [side_table]}") + 1
    reach = next(d["message"] for d in diags if "'at_sign'" in d["message"])
    assert "'sign'" in reach and "reaches at most" in reach
    assert _run(["validate", str(prob)]) == 0
    _, err = capsys.readouterr()
    assert err.count(": warning: ") == 3


def test_validate_is_quiet_about_good_places(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["validate", str(PROBLEMS / "spot_erase_board.yaml"), "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["diagnostics"] == []


@pytest.mark.slow
def test_plan_says_when_it_replaced_a_nominal_pose(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    # the sign within reach; its place's nominal base pose inside the crate
    prob = _variant(tmp_path, "replaced", LOW, CRATE,
                    ("at_sign: {base: [0.5, 1.1, 1.5708]", "at_sign: {base: [0.4, -1.0, 1.5708]"))
    out = tmp_path / "bundle"
    assert _run(["plan", str(prob), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    plan = json.loads((out / "plan.json").read_text())
    [r] = plan["replaced_places"]
    assert r["place"] == "at_sign" and r["by"] == "Erase" and r["nominal_collides"] == ["crate"]
    assert r["nominal"] == [0.4, -1.0, 1.5708] and r["used"][1] > 0.9
    assert "not at place 'at_sign''s nominal base pose" in err and "crate" in err
