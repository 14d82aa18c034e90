"""The robot's own parts named in a collision (issue 11): links by the joint group they
move with, a held object with the group holding it. Real PyBullet world."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tasp_cli.manifest.load import load_problem
from tasp_cli.refine.diagnose import joint_limit
from tasp_cli.world.collision import Contact
from tasp_cli.world.scene import World
from tasp_cli.world.selfcontact import SelfContact, group_of_link, self_contacts

ROOT = Path(__file__).parents[2]


def test_left_arm_against_the_jar_the_right_arm_holds() -> None:
    lp = load_problem(ROOT / "problems" / "bimanual_peanut_butter.yaml")
    with World.from_problem(lp) as w:
        w.attach("j0", "right")
        left_link = w.tip_link("left")
        assert group_of_link(w, left_link) == "left"
        assert group_of_link(w, w.tip_link("right")) == "right"
        found = self_contacts(w, [Contact(w.robot_name, left_link, "j0", "shape0", 0.01),
                                  Contact("j0", "shape0", "table", "shape0", 0.01)])
        assert found == [SelfContact("left", "right", "j0")]
        assert found[0].describe() == "the left arm collides with the right arm holding j0"
        both = self_contacts(w, [Contact(w.robot_name, left_link, w.robot_name,
                                         w.tip_link("right"), 0.01)])
        assert [c.describe() for c in both] == ["the left arm collides with the right arm"]


def test_joint_limit_diagnosis_names_the_joint_and_its_range() -> None:
    lp = load_problem(ROOT / "problems" / "bimanual_peanut_butter.yaml")
    with World.from_problem(lp) as w:
        joints = w.group_joints("left")
        lo, hi = w.joint_limits(joints)
        q = (lo + hi) / 2
        q[3] = hi[3] - 0.001
        d = joint_limit(w, joints, np.asarray(q))
    assert d["kind"] == "joint_limit"
    assert [j["joint"] for j in d["joints"]] == [joints[3]]
    assert d["joints"][0]["range"] == [round(float(lo[3]), 4), round(float(hi[3]), 4)]
