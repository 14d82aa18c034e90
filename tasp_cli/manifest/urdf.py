"""A light URDF reader: links, joints, limits. No PyBullet, so ``tasp validate`` stays fast.

Why: validation must check that joints and links named in a manifest exist and that
named configurations are within limits, without starting a physics engine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

MOVABLE = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class JointInfo:
    name: str
    type: str
    parent: str
    child: str
    lower: float
    upper: float
    velocity: float
    #: the joint frame in the parent link's frame, and the motion axis in the joint frame
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)

    @property
    def movable(self) -> bool:
        return self.type in MOVABLE


@dataclass
class UrdfInfo:
    name: str
    links: list[str] = field(default_factory=list)
    joints: dict[str, JointInfo] = field(default_factory=dict)
    #: the files its <mesh filename=...> elements name, as written
    files: list[str] = field(default_factory=list)

    def movable_joints(self) -> list[str]:
        return [n for n, j in self.joints.items() if j.movable]


class UrdfError(Exception):
    """The file is not a readable URDF; the message says why."""


_CACHE: dict[tuple[str, float], UrdfInfo] = {}


def read_urdf(path: Path) -> UrdfInfo:
    """Parse a URDF's kinematic skeleton (cached per path and mtime)."""
    import xml.etree.ElementTree as ET

    try:
        key = (str(path.resolve()), path.stat().st_mtime)
    except OSError as exc:
        raise UrdfError(f"cannot read URDF: {exc.strerror}") from None
    if key in _CACHE:
        return _CACHE[key]
    if path.stat().st_size > 64 * 1024 * 1024:
        raise UrdfError("URDF file is larger than 64 MB")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise UrdfError(f"not a valid URDF (XML error: {exc})") from None
    if root.tag != "robot":
        raise UrdfError(f"not a URDF: root element is <{root.tag}>, expected <robot>")
    info = UrdfInfo(name=root.get("name", ""))
    info.links = [link.get("name", "") for link in root.findall("link")]
    info.files = sorted({m.get("filename", "") for m in root.iter("mesh") if m.get("filename")})
    for j in root.findall("joint"):
        jtype = j.get("type", "")
        limit = j.find("limit")
        lower, upper, vel = -math.inf, math.inf, math.inf
        if limit is not None:
            try:
                lower = float(limit.get("lower", "0"))
                upper = float(limit.get("upper", "0"))
                vel = float(limit.get("velocity", "inf"))
            except ValueError:
                raise UrdfError(f"joint '{j.get('name')}' has a non-numeric limit") from None
        if jtype == "continuous":
            lower, upper = -math.inf, math.inf
        parent = j.find("parent")
        child = j.find("child")
        origin, axis = j.find("origin"), j.find("axis")
        info.joints[j.get("name", "")] = JointInfo(
            name=j.get("name", ""), type=jtype,
            parent=parent.get("link", "") if parent is not None else "",
            child=child.get("link", "") if child is not None else "",
            lower=lower, upper=upper, velocity=vel,
            xyz=_vec(origin, "xyz", (0.0, 0.0, 0.0)), rpy=_vec(origin, "rpy", (0.0, 0.0, 0.0)),
            axis=_vec(axis, "xyz", (1.0, 0.0, 0.0)))
    _CACHE[key] = info
    return info


def _vec(el: object, attr: str, default: tuple[float, float, float]
         ) -> tuple[float, float, float]:
    """A three-number attribute (``xyz``, ``rpy``) of an element, or the default."""
    text = el.get(attr) if el is not None else None  # type: ignore[attr-defined]
    if not text:
        return default
    try:
        x, y, z = (float(v) for v in text.split())
    except ValueError:
        return default
    return (x, y, z)
