"""Cross-reference checks of a manifest's robot against its URDF.

The URDF is read once here (its problems are reported, not raised), and every name the
robot section uses is looked up in it: the planar base's joints and their kinds, each
group's joints, tip and gripper, named configurations within joint limits, allowed
contacts' links and per-joint accelerations. A joint belongs to one group, so a second
use is reported where it is made, with the line of the first.
"""

from __future__ import annotations

from typing import Any

from tasp_cli.manifest.load import LoadedManifest
from tasp_cli.manifest.messages import plural
from tasp_cli.manifest.model import PlanarBase, Robot
from tasp_cli.manifest.report import Reporter, check_limits, file_problem
from tasp_cli.manifest.urdf import UrdfError, UrdfInfo, read_urdf

Path = tuple[Any, ...]


def check_robot(r: Reporter, lm: LoadedManifest,
                types: dict[str, str | None]) -> UrdfInfo | None:
    """Report what in ``lm``'s robot section does not match its URDF; the URDF's
    skeleton, or None when it is missing or unreadable (then only the checks that need
    no URDF run)."""
    robot = lm.model.robot
    info = _read(r, lm)
    joints = _Joints(r, info)
    if isinstance(robot.base, PlanarBase):
        _check_base(r, robot.base, joints)
    _check_groups(r, robot, joints, info, types)
    _check_configurations(r, robot, info)
    if info:
        _check_urdf_names(r, robot, info)
    return info


def _read(r: Reporter, lm: LoadedManifest) -> UrdfInfo | None:
    urdf = lm.model.robot.urdf
    bad = file_problem("URDF file", urdf, lm.base_dir)
    if bad is not None:
        r.error(("robot", "urdf"), *bad)
        return None
    try:
        return read_urdf(lm.resolve(urdf))
    except UrdfError as exc:
        r.error(("robot", "urdf"), "bad-urdf", f"{urdf}: {exc}")
        return None


class _Joints:
    """Which part of the robot uses each joint, and the URDF's word on each use."""

    def __init__(self, r: Reporter, info: UrdfInfo | None) -> None:
        self.r, self.info = r, info
        self.urdf: dict[str, Any] = info.joints if info else {}
        self.owner: dict[str, tuple[str, Path]] = {}

    def use(self, path: Path, name: str, user: str) -> None:
        r = self.r
        if name in self.owner:
            first, fpath = self.owner[name]
            r.error(path, "duplicate-joint", f"joint '{name}' is already used by {first} "
                    f"(line {r.line_of(fpath)}): a joint belongs to one group")
            return
        self.owner[name] = (user, path)
        if self.info is None:
            return
        if name not in self.urdf:
            r.unknown(path, "URDF joint", name, self.info.movable_joints())
        elif not self.urdf[name].movable:
            r.error(path, "fixed-joint", f"joint '{name}' is {self.urdf[name].type} in the "
                    "URDF, not movable")


def _check_base(r: Reporter, base: PlanarBase, joints: _Joints) -> None:
    """x and y prismatic, yaw revolute or continuous (continuous wanted: a base turns
    without end)."""
    urdf = joints.urdf
    for i, name in enumerate(base.joints):
        path = ("robot", "base", "joints", i)
        joints.use(path, name, "the planar base")
        known = joints.info is not None and name in urdf
        want = ("prismatic",) if i < 2 else ("revolute", "continuous")
        if known and urdf[name].movable and urdf[name].type not in want:
            r.error(path, "bad-joint",
                    f"planar base joint {i + 1} ('{name}') must be {' or '.join(want)}, "
                    f"is {urdf[name].type}")
        elif i == 2 and known and urdf[name].type == "revolute":
            r.warn(path, "base-yaw-revolute",
                   f"the base's yaw joint '{name}' is revolute in the URDF: a base turns "
                   "without end, and a motion turning through +-pi leaves its limits "
                   "(tasp inspect fails it); declare it continuous")


def _check_groups(r: Reporter, robot: Robot, joints: _Joints, info: UrdfInfo | None,
                  types: dict[str, str | None]) -> None:
    for gname, group in robot.groups.items():
        gp = ("robot", "groups", gname)
        for i, name in enumerate(group.joints):
            joints.use((*gp, "joints", i), name, f"group '{gname}'")
        if group.tip and info and group.tip not in info.links:
            r.unknown((*gp, "tip"), "URDF link", group.tip, info.links)
        if group.gripper:
            for i, name in enumerate(group.gripper.joints):
                joints.use((*gp, "gripper", "joints", i), name,
                           f"the gripper of group '{gname}'")
            for key in ("open", "closed"):
                check_limits(r, (*gp, "gripper", key), group.gripper.joints,
                             getattr(group.gripper, key), info,
                             context=f" (gripper '{key}' of group '{gname}')")
        if group.type and group.type not in types:
            r.unknown((*gp, "type"), "type", group.type, types)


def _check_configurations(r: Reporter, robot: Robot, info: UrdfInfo | None) -> None:
    for cname, groups in robot.configurations.items():
        for gname, values in groups.items():
            cp = ("robot", "configurations", cname, gname)
            group = robot.groups.get(gname)
            if group is None:
                r.unknown(cp, "joint group", gname, robot.groups, key=True)
                continue
            if len(values) != len(group.joints):
                r.error(cp, "bad-length", f"configuration '{cname}' gives "
                        f"{plural(len(values), 'value')} for group '{gname}', which has "
                        f"{plural(len(group.joints), 'joint')}")
                continue
            check_limits(r, cp, group.joints, values, info)


def _check_urdf_names(r: Reporter, robot: Robot, info: UrdfInfo) -> None:
    for i, pair in enumerate(robot.allowed_contacts):
        for k, link in enumerate(pair):
            if link not in info.links:
                r.unknown(("robot", "allowed_contacts", i, k), "URDF link", link, info.links)
    movable = info.movable_joints()
    for joint in robot.accelerations:
        if joint not in movable:
            r.unknown(("robot", "accelerations", joint), "movable URDF joint", joint,
                      movable, key=True)
