"""The robot models in robots/: joints, limits, frames, named configurations and reach.

Real pybullet in DIRECT mode. The named configurations below are the ones documented in
robots/README.md; a planner starts from them, so they must be within limits, free of
self-collision and physically holdable. Randomness comes from seeded numpy Generators.
"""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np
import pybullet as p
import pybullet_data
import pytest

ROBOTS = Path(__file__).parents[2] / "robots"
SPOT_URDF = ROBOTS / "spot_arm.urdf"
IIWA_URDF = ROBOTS / "bimanual_iiwa.urdf"
KUKA_SOURCE = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"

REVOLUTE, PRISMATIC, FIXED = p.JOINT_REVOLUTE, p.JOINT_PRISMATIC, p.JOINT_FIXED
CONTACT = 1e-3  # two links closer than 1 mm count as touching
CONTINUOUS = {"base_yaw"}

SPOT_ARM = ("arm_sh0", "arm_sh1", "arm_el0", "arm_el1", "arm_wr0", "arm_wr1")
SPOT_JOINTS = {  # name: (type, lower, upper)
    "base_x": (PRISMATIC, -20.0, 20.0),
    "base_y": (PRISMATIC, -20.0, 20.0),
    "base_yaw": (REVOLUTE, 0.0, -1.0),   # continuous: PyBullet's "no limit" (lower > upper)
    "arm_sh0": (REVOLUTE, -2.61799, 3.14159),
    "arm_sh1": (REVOLUTE, -3.14159, 0.5236),
    "arm_el0": (REVOLUTE, 0.0, 3.14159),
    "arm_el1": (REVOLUTE, -2.79253, 2.79253),
    "arm_wr0": (REVOLUTE, -1.8326, 1.8326),
    "arm_wr1": (REVOLUTE, -2.87979, 2.87979),
    "arm_f1x": (REVOLUTE, -1.57, 0.0),
    "gripper_tip_joint": (FIXED, None, None),
}
SPOT_CONFIGS = {  # arm joints in SPOT_ARM order, gripper closed
    "stow": {**dict(zip(SPOT_ARM, (0.0, -3.1, 3.1, 0.0, 0.0, 0.0), strict=True)), "arm_f1x": 0.0},
    "ready": {
        **dict(zip(SPOT_ARM, (0.0, -1.14, 2.25, 0.0, -1.11, 0.0), strict=True)),
        "arm_f1x": 0.0,
    },
}

IIWA_HOME = (0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0)  # the same vector for both arms
FINGERS = ("left_finger_l", "left_finger_r", "right_finger_l", "right_finger_r")
IIWA_CONFIGS = {
    "home": {
        **{f"{s}_j{k}": v for s in ("left", "right") for k, v in enumerate(IIWA_HOME, 1)},
        **dict.fromkeys(FINGERS, 0.0),
    },
    "home_open": {
        **{f"{s}_j{k}": v for s in ("left", "right") for k, v in enumerate(IIWA_HOME, 1)},
        **dict.fromkeys(FINGERS, 0.04),
    },
}
# Non-adjacent pairs that touch by design: the two fingers of a closed gripper (siblings).
IIWA_ALLOWED = {
    frozenset({"left_finger_l_link", "left_finger_r_link"}),
    frozenset({"right_finger_l_link", "right_finger_r_link"}),
}
TABLE_TARGETS = ((0.5, 0.3, 0.85), (0.5, -0.3, 0.85), (0.65, 0.0, 0.85))
TABLE_IDS = ["left_corner", "right_corner", "centre"]
# corners of the whole table region x in [0.4, 0.9], y in [-0.4, 0.4]
REGION_CORNERS = ((0.4, 0.4, 0.85), (0.4, -0.4, 0.85), (0.9, 0.4, 0.85), (0.9, -0.4, 0.85))


class Robot:
    """A URDF loaded in its own DIRECT client, with name lookups and FK helpers."""

    def __init__(self, urdf: Path, flags: int = 0) -> None:
        self.cid = p.connect(p.DIRECT)
        self.body = p.loadURDF(str(urdf), useFixedBase=True, flags=flags, physicsClientId=self.cid)
        self.base_name = p.getBodyInfo(self.body, physicsClientId=self.cid)[0].decode()
        self.name = p.getBodyInfo(self.body, physicsClientId=self.cid)[1].decode()
        n = p.getNumJoints(self.body, physicsClientId=self.cid)
        self.info = [p.getJointInfo(self.body, j, physicsClientId=self.cid) for j in range(n)]
        self.joint = {i[1].decode(): i[0] for i in self.info}
        self.link = {self.base_name: -1, **{i[12].decode(): i[0] for i in self.info}}
        self.link_name = {v: k for k, v in self.link.items()}
        self.parent = {i[0]: i[16] for i in self.info}
        self.movable = [i[0] for i in self.info if i[2] != FIXED]

    def close(self) -> None:
        p.disconnect(self.cid)

    def limits(self, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        idx = [self.joint[n] for n in names]
        return (np.array([self.info[j][8] for j in idx]), np.array([self.info[j][9] for j in idx]))

    def set(self, q: Mapping[str, float], reset_others: bool = True) -> None:
        if reset_others:
            for j in self.movable:
                p.resetJointState(self.body, j, 0.0, physicsClientId=self.cid)
        for name, v in q.items():
            p.resetJointState(self.body, self.joint[name], v, physicsClientId=self.cid)

    def frame(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        """World position and 3x3 rotation of a link frame (not its centre of mass)."""
        i = self.link[link]
        if i == -1:
            pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        else:
            s = p.getLinkState(
                self.body, i, computeForwardKinematics=True, physicsClientId=self.cid
            )
            pos, orn = s[4], s[5]  # the link frame; s[0] would be the centre of mass
        return np.array(pos), np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)

    def positions(self) -> np.ndarray:
        return np.array(
            [p.getJointState(self.body, j, physicsClientId=self.cid)[0] for j in self.movable]
        )

    def self_contacts(self) -> set[frozenset[str]]:
        """Penetrating pairs as a planner sees them: pybullet's own self-collision filter."""
        p.performCollisionDetection(physicsClientId=self.cid)
        cps = p.getContactPoints(self.body, self.body, physicsClientId=self.cid)
        return {frozenset({self.link_name[c[3]], self.link_name[c[4]]}) for c in cps if c[8] < 0}

    def aabb(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = p.getAABB(self.body, self.link[link], physicsClientId=self.cid)
        return np.array(lo), np.array(hi)

    def distance(self, a: str, b: str, max_d: float = 1.0) -> float:
        pts = p.getClosestPoints(
            self.body, self.body, max_d, self.link[a], self.link[b], physicsClientId=self.cid
        )
        return min((pt[8] for pt in pts), default=math.inf)

    def touching(self, margin: float = CONTACT) -> set[frozenset[str]]:
        """Pairs of links (not parent and child) closer than margin."""
        out = set()
        for a, b in itertools.combinations(sorted(self.link.values()), 2):
            if self.parent.get(b) == a:
                continue
            if p.getClosestPoints(self.body, self.body, margin, a, b, physicsClientId=self.cid):
                out.add(frozenset({self.link_name[a], self.link_name[b]}))
        return out


@pytest.fixture(scope="module")
def spot() -> Iterator[Robot]:
    r = Robot(SPOT_URDF)
    yield r
    r.close()


@pytest.fixture(scope="module")
def iiwa() -> Iterator[Robot]:
    r = Robot(IIWA_URDF)
    yield r
    r.close()


def within_limits(robot: Robot, q: Mapping[str, float]) -> bool:
    lo, hi = robot.limits(tuple(q))
    v = np.array(list(q.values()))
    return bool(np.all(v >= lo) and np.all(v <= hi))


# --- both robots ----------------------------------------------------------------------------


@pytest.mark.parametrize("urdf", [SPOT_URDF, IIWA_URDF], ids=["spot", "iiwa"])
def test_urdf_is_primitive_only_and_fully_specified(urdf: Path) -> None:
    root = ET.parse(urdf).getroot()
    assert not root.findall(".//mesh"), "no meshes: primitives keep collision checks fast"
    for j in root.findall("joint"):
        if j.get("type") == "fixed":
            continue
        lim = j.find("limit")
        assert lim is not None, j.get("name")
        # a continuous joint has no position limits (URDF ignores them)
        need = {"effort", "velocity"} | (set() if j.get("type") == "continuous"
                                         else {"lower", "upper"})
        assert need <= set(lim.attrib), j.get("name")
    for link in root.findall("link"):
        inertial = link.find("inertial")
        assert inertial is not None, link.get("name")
        assert float(inertial.find("mass").get("value")) > 0, link.get("name")
        ine = inertial.find("inertia")
        ixx, iyy, izz = (float(ine.get(k)) for k in ("ixx", "iyy", "izz"))
        assert min(ixx, iyy, izz) > 0, link.get("name")
        # a physical inertia tensor satisfies the triangle inequalities
        assert ixx + iyy >= izz and iyy + izz >= ixx and ixx + izz >= iyy, link.get("name")


@pytest.mark.parametrize("which", ["spot", "iiwa"])
def test_movable_joints_have_usable_limits(which: str, request: pytest.FixtureRequest) -> None:
    robot: Robot = request.getfixturevalue(which)
    assert robot.movable
    for j in robot.movable:
        name, lower, upper, effort, velocity = (robot.info[j][k] for k in (1, 8, 9, 10, 11))
        # a continuous joint (a base's yaw) has none: PyBullet reports lower > upper
        assert lower < upper or name.decode() in CONTINUOUS, name
        assert velocity > 0, name
        assert effort > 0, name


@pytest.mark.parametrize(
    ("which", "config"),
    [("spot", "stow"), ("spot", "ready"), ("iiwa", "home"), ("iiwa", "home_open")],
)
def test_gravity_holds_named_configurations(which: str, config: str) -> None:
    """Inertials are sane: position control holds each named configuration under gravity."""
    robot = Robot(SPOT_URDF if which == "spot" else IIWA_URDF)
    try:
        q = (SPOT_CONFIGS if which == "spot" else IIWA_CONFIGS)[config]
        robot.set(q)
        target = robot.positions()
        p.setGravity(0, 0, -9.81, physicsClientId=robot.cid)
        p.setJointMotorControlArray(
            robot.body,
            robot.movable,
            p.POSITION_CONTROL,
            targetPositions=target,
            forces=[robot.info[j][10] for j in robot.movable],
            physicsClientId=robot.cid,
        )
        for _ in range(240):
            p.stepSimulation(physicsClientId=robot.cid)
        now = robot.positions()
        assert np.all(np.isfinite(now))
        assert np.max(np.abs(now - target)) < 0.01
    finally:
        robot.close()


# --- Spot -----------------------------------------------------------------------------------


def test_spot_joints(spot: Robot) -> None:
    assert spot.name == "spot"
    assert spot.base_name == "world_link"
    for name, (jtype, lower, upper) in SPOT_JOINTS.items():
        info = spot.info[spot.joint[name]]
        assert info[2] == jtype, name
        if lower is not None:
            assert info[8] == pytest.approx(lower) and info[9] == pytest.approx(upper), name
    movable = [spot.info[j][1].decode() for j in spot.movable]
    assert movable == ["base_x", "base_y", "base_yaw", *SPOT_ARM, "arm_f1x"]
    axes = {n: np.array(spot.info[spot.joint[n]][13]) for n in ("base_x", "base_y", "base_yaw")}
    assert axes["base_x"] == pytest.approx([1, 0, 0])
    assert axes["base_y"] == pytest.approx([0, 1, 0])
    assert axes["base_yaw"] == pytest.approx([0, 0, 1])
    assert spot.info[spot.joint["base_yaw"]][12].decode() == "body"


def test_spot_base_joints_place_the_body(spot: Robot) -> None:
    spot.set({"base_x": 1.5, "base_y": -2.0, "base_yaw": math.pi / 2})
    pos, rot = spot.frame("body")
    assert pos == pytest.approx([1.5, -2.0, 0.0], abs=1e-9)
    assert rot[:, 0] == pytest.approx([0, 1, 0], abs=1e-6)  # +x forward, yawed to world +y
    spot.set({})


def test_spot_body_fits_footprint(spot: Robot) -> None:
    spot.set({})
    lo, hi = spot.aabb("body")  # the torso box and the four legs
    tol = 0.004  # pybullet pads AABBs slightly
    assert lo[:2] == pytest.approx([-0.55, -0.25], abs=tol)
    assert hi == pytest.approx([0.55, 0.25, 0.6], abs=tol)
    assert 0.0 < lo[2] < 0.02  # feet 1 cm above the floor: no standing contact with it


@pytest.mark.parametrize("config", sorted(SPOT_CONFIGS))
def test_spot_named_configurations_valid(spot: Robot, config: str) -> None:
    q = SPOT_CONFIGS[config]
    assert within_limits(spot, q)
    spot.set(q)
    assert spot.touching() == set()


def test_spot_stow_is_folded_over_the_body(spot: Robot) -> None:
    spot.set(SPOT_CONFIGS["stow"])
    arm_links = [n for n in spot.link if n.startswith("arm_link")] + ["gripper_tip"]
    lows, highs = zip(*(spot.aabb(n) for n in arm_links), strict=True)
    lo, hi = np.min(lows, axis=0), np.max(highs, axis=0)
    assert lo[0] > -0.55 and hi[0] < 0.55 and lo[1] > -0.25 and hi[1] < 0.25
    assert hi[2] < 0.9  # compact: at most 0.3 m above the body top
    for n in arm_links:
        if n != "arm_link_sh0":  # the shoulder turret sits on the body top
            assert spot.aabb(n)[0][2] > 0.6, f"{n} dips into the body"
    shoulder = spot.frame("arm_link_sh1")[0]
    assert np.linalg.norm(spot.frame("gripper_tip")[0] - shoulder) < 0.3


def test_spot_ready_holds_the_gripper_in_front(spot: Robot) -> None:
    spot.set(SPOT_CONFIGS["ready"])
    shoulder = spot.frame("arm_link_sh1")[0]
    tip, rot = spot.frame("gripper_tip")
    assert tip - shoulder == pytest.approx([0.6, 0.0, 0.0], abs=0.01)
    assert rot[:, 0] == pytest.approx([1, 0, 0], abs=0.01)  # approach axis level, forward


def test_spot_reach(spot: Robot) -> None:
    spot.set({})
    shoulder = spot.frame("arm_link_sh1")[0]  # shoulder pitch joint origin
    tip, rot = spot.frame("gripper_tip")
    reach = float(np.linalg.norm(tip - shoulder))
    assert 0.8 < reach < 1.0
    assert rot[:, 0] == pytest.approx([1, 0, 0], abs=1e-6)  # straight arm: tip +x along it
    # The forearm is offset 0.1 m above the elbow axis, so the all-zero arm is not quite the
    # farthest pose: the bound is the sum of the rigid segment lengths, under 1 cm more.
    elbow, wrist = spot.frame("arm_link_el0")[0], spot.frame("arm_link_wr0")[0]
    bound = sum(np.linalg.norm(b - a) for a, b in ((shoulder, elbow), (elbow, wrist), (wrist, tip)))
    assert reach <= bound < min(reach + 0.01, 1.0)
    lo, hi = spot.limits(SPOT_ARM)
    rng = np.random.default_rng(7)
    for q in rng.uniform(lo, hi, size=(200, len(SPOT_ARM))):
        spot.set(dict(zip(SPOT_ARM, q, strict=True)))
        assert np.linalg.norm(spot.frame("gripper_tip")[0] - shoulder) <= bound + 1e-6


def test_spot_gripper_tip_sits_between_the_jaws(spot: Robot) -> None:
    """A 3.8 cm ball centred on gripper_tip fits the open jaws and is clamped when closed."""
    ball = p.createMultiBody(
        0,
        p.createCollisionShape(p.GEOM_SPHERE, radius=0.019, physicsClientId=spot.cid),
        physicsClientId=spot.cid,
    )
    gripper = {spot.link[n] for n in ("arm_link_wr1", "arm_link_fngr", "arm_link_wr0")}

    def hits(q: Mapping[str, float]) -> set[str]:
        spot.set(q)
        tip = spot.frame("gripper_tip")[0]
        p.resetBasePositionAndOrientation(
            ball, tip.tolist(), (0, 0, 0, 1), physicsClientId=spot.cid
        )
        pts = p.getClosestPoints(ball, spot.body, 0.0, physicsClientId=spot.cid)
        return {spot.link_name[pt[4]] for pt in pts if pt[4] in gripper}

    try:
        for roll in (0.0, 1.0):
            assert hits({"arm_wr1": roll, "arm_f1x": 0.0}) == {"arm_link_fngr"}
            assert hits({"arm_wr1": roll, "arm_f1x": -1.0}) == set()
    finally:
        p.removeBody(ball, physicsClientId=spot.cid)
    # the tip lies on the wrist roll axis: rolling the wrist leaves it in place
    spot.set({"arm_wr1": 0.0})
    tip = spot.frame("gripper_tip")[0]
    spot.set({"arm_wr1": 2.0})
    assert spot.frame("gripper_tip")[0] == pytest.approx(tip, abs=1e-6)


def test_spot_self_collision_is_detected(spot: Robot) -> None:
    """The checker is not vacuous: the arm pitched down into the body collides."""
    spot.set({"arm_sh1": 0.5236})
    assert frozenset({"body", "arm_link_sh1"}) in spot.touching(0.0)
    flagged = Robot(SPOT_URDF, flags=p.URDF_USE_SELF_COLLISION)
    try:
        flagged.set({"arm_sh1": 0.5236})
        assert frozenset({"body", "arm_link_sh1"}) in flagged.self_contacts()
        for q in SPOT_CONFIGS.values():
            flagged.set(q)
            assert flagged.self_contacts() == set()
    finally:
        flagged.close()


# --- bimanual iiwa --------------------------------------------------------------------------


def test_iiwa_joints(iiwa: Robot) -> None:
    assert iiwa.name == "bimanual_iiwa"
    assert iiwa.base_name == "torso"
    src = {j.get("name"): j for j in ET.parse(KUKA_SOURCE).getroot().findall("joint")}
    for side in ("left", "right"):
        for k in range(1, 8):
            info = iiwa.info[iiwa.joint[f"{side}_j{k}"]]
            lim = src[f"lbr_iiwa_joint_{k}"].find("limit")
            assert info[2] == REVOLUTE
            assert info[8] == pytest.approx(float(lim.get("lower")))
            assert info[9] == pytest.approx(float(lim.get("upper")))
            assert info[11] == pytest.approx(float(lim.get("velocity")))
        for f in ("l", "r"):
            info = iiwa.info[iiwa.joint[f"{side}_finger_{f}"]]
            assert info[2] == PRISMATIC
            assert (info[8], info[9]) == pytest.approx((0.0, 0.04))
        assert iiwa.info[iiwa.joint[f"{side}_tip_joint"]][2] == FIXED
        assert f"{side}_tip" in iiwa.link
    assert len(iiwa.movable) == 18


def test_iiwa_kinematics_match_pybullet_data(iiwa: Robot) -> None:
    """Each arm is the pybullet_data iiwa, link frame for link frame, placed at its link_0."""
    rng = np.random.default_rng(3)
    for side in ("left", "right"):
        base = p.getLinkState(
            iiwa.body,
            iiwa.link[f"{side}_link_0"],
            computeForwardKinematics=True,
            physicsClientId=iiwa.cid,
        )
        ref = p.loadURDF(
            str(KUKA_SOURCE), base[4], base[5], useFixedBase=True, physicsClientId=iiwa.cid
        )
        try:
            names = tuple(f"{side}_j{k}" for k in range(1, 8))
            lo, hi = iiwa.limits(names)
            for q in rng.uniform(lo, hi, size=(5, 7)):
                iiwa.set(dict(zip(names, q, strict=True)))
                for k in range(7):
                    p.resetJointState(ref, k, q[k], physicsClientId=iiwa.cid)
                for k in range(7):
                    s = p.getLinkState(
                        ref, k, computeForwardKinematics=True, physicsClientId=iiwa.cid
                    )
                    ref_rot = np.array(p.getMatrixFromQuaternion(s[5])).reshape(3, 3)
                    pos, rot = iiwa.frame(f"{side}_link_{k + 1}")
                    assert pos == pytest.approx(s[4], abs=1e-6)
                    assert rot == pytest.approx(ref_rot, abs=1e-6)
        finally:
            p.removeBody(ref, physicsClientId=iiwa.cid)
    iiwa.set({})


def test_iiwa_tip_frames(iiwa: Robot) -> None:
    for side in ("left", "right"):
        for opening in (0.0, 0.02, 0.04):
            iiwa.set({f"{side}_finger_l": opening, f"{side}_finger_r": opening})
            flange_pos, flange_rot = iiwa.frame(f"{side}_link_7")
            tip, rot = iiwa.frame(f"{side}_tip")
            assert tip == pytest.approx(flange_pos + 0.12 * flange_rot[:, 2], abs=1e-6)
            assert rot == pytest.approx(flange_rot, abs=1e-6)  # +z = approach, as the flange
            gap = iiwa.distance(f"{side}_finger_l_link", f"{side}_finger_r_link")
            assert gap == pytest.approx(2 * opening, abs=1e-4)
            fl, fr = (iiwa.frame(f"{side}_finger_{f}_link")[0] for f in ("l", "r"))
            assert (fl + fr) / 2 - tip == pytest.approx(flange_rot[:, 2] * -0.035, abs=1e-6)
    iiwa.set({})


@pytest.mark.parametrize("config", sorted(IIWA_CONFIGS))
def test_iiwa_home_valid(iiwa: Robot, config: str) -> None:
    q = IIWA_CONFIGS[config]
    assert within_limits(iiwa, q)
    iiwa.set(q)
    touching = iiwa.touching()
    assert touching - IIWA_ALLOWED == set()
    assert touching == (IIWA_ALLOWED if config == "home" else set())  # closed fingers touch
    for side, sign in (("left", 1), ("right", -1)):
        tip, rot = iiwa.frame(f"{side}_tip")
        assert tip[2] > 1.05 and sign * tip[1] > 0.1  # raised above the table, own side
        assert rot[:, 2] @ np.array([0, 0, -1]) > 0.99  # pointing down
    assert iiwa.distance("left_palm", "right_palm") > 0.1


def solve_ik(
    robot: Robot,
    side: str,
    target: tuple[float, float, float],
    rng: np.random.Generator,
    down: bool = False,
    restarts: int = 20,
) -> np.ndarray | None:
    """IK from random seeds, projected into the limits, accepted only if collision-free.

    down: also require the approach axis (tip +z) to point straight down (within 0.05 rad).
    """
    names = tuple(f"{side}_j{k}" for k in range(1, 8))
    arm = [robot.joint[n] for n in names]
    lo, hi = robot.limits(names)
    tip = robot.link[f"{side}_tip"]
    orn = p.getQuaternionFromEuler((math.pi, 0.0, 0.0)) if down else None
    for _ in range(restarts):
        q = rng.uniform(lo, hi)
        for _ in range(8):
            robot.set(dict(zip(names, q, strict=True)), reset_others=False)
            sol = p.calculateInverseKinematics(
                robot.body,
                tip,
                target,
                orn,
                maxNumIterations=100,
                residualThreshold=1e-6,
                physicsClientId=robot.cid,
            )
            q = np.array([sol[robot.movable.index(j)] for j in arm])
            q = np.clip((q + math.pi) % (2 * math.pi) - math.pi, lo, hi)
        robot.set(dict(zip(names, q, strict=True)), reset_others=False)
        pos, rot = robot.frame(f"{side}_tip")
        if np.linalg.norm(pos - np.array(target)) > 0.01:
            continue
        if down and rot[2, 2] > -math.cos(0.05):
            continue
        if not robot.touching(0.0) - IIWA_ALLOWED:
            return q
    return None


@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize(
    "target",
    TABLE_TARGETS + REGION_CORNERS,
    ids=[*TABLE_IDS, "near_left", "near_right", "far_left", "far_right"],
)
def test_iiwa_reaches_table(iiwa: Robot, side: str, target: tuple[float, float, float]) -> None:
    iiwa.set(IIWA_CONFIGS["home_open"])  # the other arm waits at home
    q = solve_ik(iiwa, side, target, np.random.default_rng(11))
    assert q is not None, f"{side} arm cannot reach {target}"
    lo, hi = iiwa.limits(tuple(f"{side}_j{k}" for k in range(1, 8)))
    assert np.all(q >= lo) and np.all(q <= hi)
    assert np.linalg.norm(iiwa.frame(f"{side}_tip")[0] - np.array(target)) < 0.01


@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize("target", TABLE_TARGETS, ids=TABLE_IDS)
def test_iiwa_grasps_from_above(iiwa: Robot, side: str, target: tuple[float, float, float]) -> None:
    iiwa.set(IIWA_CONFIGS["home_open"])
    q = solve_ik(iiwa, side, target, np.random.default_rng(13), down=True)
    assert q is not None, f"{side} arm cannot reach {target} pointing down"
    assert iiwa.frame(f"{side}_tip")[1][:, 2] == pytest.approx([0, 0, -1], abs=0.05)


def test_iiwa_self_collision_filter_agrees() -> None:
    """pybullet's own self-collision (what a fast checker uses) sees home as free."""
    flagged = Robot(IIWA_URDF, flags=p.URDF_USE_SELF_COLLISION)
    try:
        for q in IIWA_CONFIGS.values():
            flagged.set(q)
            assert flagged.self_contacts() - IIWA_ALLOWED == set()
        flagged.set({"left_j1": -math.pi / 2, "left_j2": math.pi / 2})  # swung into the right arm
        assert frozenset({"left_link_3", "right_link_2"}) in flagged.self_contacts()
        flagged.set({"left_j2": -1.5, "left_j4": 2.0})  # folded back onto the torso
        assert frozenset({"left_palm", "torso"}) in flagged.self_contacts()
    finally:
        flagged.close()


def test_iiwa_arms_share_the_middle(iiwa: Robot) -> None:
    """Both arms reach the table centre, so they can get in each other's way there."""
    iiwa.set(IIWA_CONFIGS["home_open"])
    rng = np.random.default_rng(5)
    left = solve_ik(iiwa, "left", TABLE_TARGETS[2], rng)
    assert left is not None
    iiwa.set(IIWA_CONFIGS["home_open"], reset_others=True)
    right = solve_ik(iiwa, "right", TABLE_TARGETS[2], rng)
    assert right is not None
    iiwa.set(
        {
            **{f"left_j{k}": v for k, v in enumerate(left, 1)},
            **{f"right_j{k}": v for k, v in enumerate(right, 1)},
        }
    )
    crossing = {
        pair
        for pair in iiwa.touching(0.0)
        if any(n.startswith("left") for n in pair) and any(n.startswith("right") for n in pair)
    }
    assert crossing
