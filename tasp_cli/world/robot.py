"""The robot body in a world: name lookups, limits, configurations, self-collision ACM.

Why these choices:
- The URDF is loaded with ``useFixedBase=True`` and self-collision on. A planar base
  is three virtual joints (x, y, yaw) in the URDF, so base and arm are one kinematic
  chain and one ``resetJointStatesMultiDof`` call moves both.
- The allowed-collision matrix (ACM) is pushed into Bullet with
  ``setCollisionFilterPair`` instead of being filtered in Python: disabled pairs never
  reach the narrow phase, so the hot path reads only contacts that matter. It holds
  adjacent links (nearest ancestors that have geometry), pairs touching at a
  known-free configuration (the named configurations and the start) and the
  manifest's ``robot.allowed_contacts``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tasp_cli.manifest.model import Group, PlanarBase, Robot
from tasp_cli.manifest.problem import RobotStart
from tasp_cli.world._pb import p, quiet
from tasp_cli.world.transforms import PoseT

#: Two links closer than this at a known-free configuration may always touch.
TOUCH = 1e-4


@dataclass
class RobotBody:
    """Index maps and limits of the loaded robot (one per world)."""

    cid: int
    body: int
    spec: Robot
    joint_index: dict[str, int] = field(default_factory=dict)
    link_index: dict[str, int] = field(default_factory=dict)
    link_name: dict[int, str] = field(default_factory=dict)
    parent: dict[int, int] = field(default_factory=dict)      # link -> parent link
    fixed_joint: dict[int, bool] = field(default_factory=dict)  # link -> joint above is fixed
    movable: list[int] = field(default_factory=list)           # DoF order (IK, Jacobians)
    lower: dict[str, float] = field(default_factory=dict)
    upper: dict[str, float] = field(default_factory=dict)
    velocity: dict[str, float] = field(default_factory=dict)
    geometric: list[int] = field(default_factory=list)         # links with collision shapes
    #: the base link's centre of mass in its URDF frame (PyBullet poses bases by it)
    base_inertial: PoseT = field(default_factory=lambda: (np.zeros(3), np.array([0, 0, 0, 1.0])))
    _joint_names: dict[int, str] = field(default_factory=dict, repr=False)

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def planar(self) -> bool:
        return isinstance(self.spec.base, PlanarBase)

    @property
    def base_joints(self) -> tuple[str, str, str] | None:
        return self.spec.base.joints if isinstance(self.spec.base, PlanarBase) else None

    @property
    def movable_names(self) -> list[str]:
        return [self.joint_name(j) for j in self.movable]

    def joint_name(self, j: int) -> str:
        return self._joint_names[j]

    def group(self, name: str) -> Group:
        try:
            return self.spec.groups[name]
        except KeyError:
            raise KeyError(f"robot '{self.name}' has no joint group '{name}' (groups: "
                           f"{', '.join(self.spec.groups)}{', base' if self.planar else ''})"
                           ) from None

    def link(self, name: str) -> int:
        try:
            return self.link_index[name]
        except KeyError:
            raise KeyError(f"robot '{self.name}' has no link '{name}'") from None

    def descendants(self, link: int) -> set[int]:
        out = {link}
        grew = True
        while grew:
            grew = False
            for child, par in self.parent.items():
                if par in out and child not in out:
                    out.add(child)
                    grew = True
        return out

    def gripper_links(self, group: str) -> set[int]:
        """Links a held object may touch: the rigid hand the tip is fixed to (walking up
        fixed joints from the tip) and everything below it (fingers, tool frames)."""
        g = self.group(group)
        if g.tip is None:
            raise ValueError(f"group '{group}' has no tip link to hold objects with")
        top = self.link(g.tip)
        while top != -1 and self.fixed_joint.get(top, False):
            top = self.parent[top]
        links = self.descendants(top)
        for j in (g.gripper.joints if g.gripper else []):
            links |= self.descendants(self.joint_index[j])
        return links



def load_robot(cid: int, urdf: Path, spec: Robot) -> RobotBody:
    flags = p.URDF_USE_SELF_COLLISION
    with quiet():
        body = p.loadURDF(str(urdf), useFixedBase=True, flags=flags, physicsClientId=cid)
    rb = RobotBody(cid, body, spec)
    dyn = p.getDynamicsInfo(body, -1, physicsClientId=cid)
    rb.base_inertial = (np.array(dyn[3], dtype=float), np.array(dyn[4], dtype=float))
    base_link = p.getBodyInfo(body, physicsClientId=cid)[0].decode()
    rb.link_index[base_link] = -1
    rb.link_name[-1] = base_link
    for j in range(p.getNumJoints(body, physicsClientId=cid)):
        info = p.getJointInfo(body, j, physicsClientId=cid)
        name, jtype, link = info[1].decode(), info[2], info[12].decode()
        rb.joint_index[name] = j
        rb._joint_names[j] = name
        rb.link_index[link] = j
        rb.link_name[j] = link
        rb.parent[j] = info[16]
        rb.fixed_joint[j] = jtype == p.JOINT_FIXED
        if jtype != p.JOINT_FIXED:
            rb.movable.append(j)
            lo, hi = float(info[8]), float(info[9])
            if lo > hi or (jtype == p.JOINT_REVOLUTE and hi - lo > 2 * math.pi):
                lo, hi = -math.pi, math.pi  # continuous: one turn, wrapped
            rb.lower[name], rb.upper[name] = lo, hi
            rb.velocity[name] = float(info[11]) if info[11] > 0 else math.inf
    if rb.base_joints:
        yaw = rb.base_joints[2]
        rb.lower[yaw], rb.upper[yaw] = -math.pi, math.pi
    rb.geometric = [lk for lk in sorted(rb.link_name)
                    if p.getCollisionShapeData(body, lk, physicsClientId=cid)]
    return rb


def named_configuration(spec: Robot, name: str) -> dict[str, float]:
    """A manifest configuration as joint -> value."""
    try:
        conf = spec.configurations[name]
    except KeyError:
        raise KeyError(f"robot '{spec.name}' has no configuration '{name}'") from None
    out: dict[str, float] = {}
    for group, values in conf.items():
        out.update(zip(spec.groups[group].joints, map(float, values), strict=True))
    return out


def start_configuration(spec: Robot, start: RobotStart) -> dict[str, float]:
    """Joint values of the problem's start: base pose and named or per-group values."""
    out: dict[str, float] = {}
    if isinstance(spec.base, PlanarBase) and start.base is not None:
        out.update(zip(spec.base.joints, map(float, start.base), strict=True))
    conf = start.configuration
    if isinstance(conf, str):
        out.update(named_configuration(spec, conf))
    elif conf is not None:
        for group, v in conf.items():
            joints = spec.groups[group].joints
            if isinstance(v, str):
                named = named_configuration(spec, v)
                out.update({j: named[j] for j in joints})
            else:
                out.update(zip(joints, map(float, v), strict=True))
    return out


def set_joints(rb: RobotBody, values: Mapping[str, float]) -> None:
    if values:
        idx = [rb.joint_index[n] for n in values]
        p.resetJointStatesMultiDof(rb.body, idx, [[float(v)] for v in values.values()],
                                   physicsClientId=rb.cid)


def self_collision_pairs(rb: RobotBody, configs: Iterable[Mapping[str, float]],
                         ) -> set[tuple[int, int]]:
    """Link pairs (a < b) whose contact is allowed; see the module docstring."""
    geo = set(rb.geometric)
    pairs: set[tuple[int, int]] = set()
    for link in geo:
        anc = rb.parent.get(link, -2)
        while anc not in geo and anc >= 0:
            anc = rb.parent[anc]
        if anc in geo:
            pairs.add((min(anc, link), max(anc, link)))
    for a_name, b_name in rb.spec.allowed_contacts:
        a, b = rb.link(a_name), rb.link(b_name)
        pairs.add((min(a, b), max(a, b)))
    current = {rb.joint_name(j): s[0] for j, s in zip(
        rb.movable, p.getJointStates(rb.body, rb.movable, physicsClientId=rb.cid), strict=True)}
    for conf in configs:
        set_joints(rb, {**current, **conf})
        for a, b in itertools.combinations(sorted(geo), 2):
            if (a, b) in pairs:
                continue
            if p.getClosestPoints(rb.body, rb.body, TOUCH, a, b, physicsClientId=rb.cid):
                pairs.add((a, b))
    set_joints(rb, current)
    return pairs
