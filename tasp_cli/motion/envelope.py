"""Kinematic envelopes resolved in a world: the geometry refinement and execution share.

A skill's envelope names targets *relative to objects* (the board, the door's handle
frame in its current static model, a tool frame on a held object). Resolving them
against the world's current poses gives world-frame goals for IK and motion
planning. Refinement resolves them against the planned world; execution-time
adjustment resolves the same relative targets against *observed* poses, which is why
this lives here, below both ``refine`` and ``simulate``.

Conventions: a grasp pose is the tip pose in the object frame; grasp symmetries
rotate the object frame about its ``axis``; approach and retreat directions are in
the tip frame; ``relative_to: initiation`` means the pose is in the tip (or tool)
frame at initiation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from tasp_cli.manifest.common import is_param, param_ref
from tasp_cli.manifest.model import (
    BaseRegion,
    GraspSet,
    Manifest,
    Skill,
    SweepBox,
    TipTarget,
)
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import (
    PoseT,
    as_pose,
    compose,
    invert,
    pose_from,
    quat_mul,
    quat_to_matrix,
    rpy_to_quat,
)

Binding = Mapping[str, str]


class EnvelopeError(ValueError):
    """The envelope cannot be resolved in this world (a name or frame is missing)."""


def bind(skill: Skill, args: Sequence[str]) -> dict[str, str]:
    """``$param`` -> object name, in the order of the skill's declared parameters."""
    names = list(skill.params)
    return {param_ref(n): a for n, a in zip(names, args, strict=False)}


def ref(name: str, binding: Binding) -> str:
    if is_param(name):
        if name not in binding:
            raise EnvelopeError(f"parameter '{name}' is not bound")
        return binding[name]
    return name


def tip_group(manifest: Manifest, group: str | None, binding: Binding) -> str:
    """The joint group a target speaks of: named, a ``?hand`` parameter bound to a group
    object (typed groups are task objects named like the group), or the only tipped one."""
    if group is not None:
        g = ref(group, binding)
        if g not in manifest.robot.groups:
            raise EnvelopeError(f"'{g}' is not a joint group of the robot")
        return g
    tipped = [g for g, spec in manifest.robot.groups.items() if spec.tip]
    if len(tipped) != 1:
        raise EnvelopeError("the target does not say which group; the robot has "
                            f"{len(tipped)} groups with a tip")
    return tipped[0]


@dataclass(frozen=True)
class TipGoal:
    """A resolved tip (or tool-frame) target, with the relative form it came from."""

    group: str
    pos: np.ndarray
    quat: np.ndarray
    tol_xyz: float
    tol_rpy: float
    tool: tuple[str, str] | None
    relative_to: str
    frame: str | None
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    #: approach (initiation) or retreat offset, in the tip frame, if any
    approach: tuple[float, float, float] | None = None
    #: for grasps: the object's pose in the tip frame once grasped
    grasp: PoseT | None = None

    @property
    def pose(self) -> PoseT:
        return self.pos, self.quat


def _reference(world: World, relative_to: str, frame: str | None, binding: Binding) -> PoseT:
    obj = ref(relative_to, binding)
    if obj == "world":
        return as_pose((0.0, 0.0, 0.0))
    try:
        return world.frame_pose(obj, frame) if frame else world.object_pose(obj)
    except KeyError as exc:
        raise EnvelopeError(f"cannot resolve '{obj}'" + (f" frame '{frame}'" if frame else "")
                            + f": {exc}") from None


def resolve_tip(world: World, manifest: Manifest, target: TipTarget, binding: Binding,
                *, initiation: Mapping[str, PoseT] | None = None) -> TipGoal:
    """World goal of one TipTarget. ``initiation`` maps group -> the tip/tool pose at
    initiation, for termination targets given ``relative_to: initiation``."""
    group = tip_group(manifest, target.group, binding)
    tool = (ref(target.tool.object, binding), target.tool.frame) if target.tool else None
    if target.relative_to == "initiation":
        if initiation is None or group not in initiation:
            raise EnvelopeError("a termination relative to the initiation needs the "
                                "initiation pose")
        base = initiation[group]
        rel = "initiation"
    else:
        base = _reference(world, target.relative_to, target.frame, binding)
        rel = ref(target.relative_to, binding)
    pos, quat = compose(base, pose_from(target.xyz, target.rpy))
    return TipGoal(group, pos, quat, target.tol.xyz, target.tol.rpy, tool, rel, target.frame,
                   target.xyz, target.rpy)


def tip_targets(value: TipTarget | list[TipTarget] | None) -> list[TipTarget]:
    if value is None:
        return []
    return value if isinstance(value, list) else [value]


def _axis_rotation(axis: str, angle: float) -> np.ndarray:
    rpy = {"x": (angle, 0.0, 0.0), "y": (0.0, angle, 0.0), "z": (0.0, 0.0, angle)}[axis]
    return rpy_to_quat(rpy)


def grasp_goals(world: World, manifest: Manifest, grasps: GraspSet, binding: Binding
                ) -> list[TipGoal]:
    """Every grasp of the set on the object as it is now (poses x symmetric alternatives),
    in a fixed order; each carries the object-in-tip transform it would create."""
    obj = ref(grasps.object, binding)
    group = tip_group(manifest, grasps.group, binding)
    obj_pose = world.object_pose(obj)
    local = (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    if grasps.frame is not None and grasps.frame in world.frames(obj):
        local = world.frame_local(obj, grasps.frame)
    approach = None
    if grasps.approach is not None:
        d = np.asarray(grasps.approach.direction, dtype=float)
        d = d / (np.linalg.norm(d) or 1.0)
        approach = tuple((d * grasps.approach.distance).tolist())
    out: list[TipGoal] = []
    n = grasps.symmetry.count
    for gp in grasps.poses:
        for k in range(n):
            # symmetric alternatives turn the grasp frame about an axis parallel to the
            # *object's* (the jar's vertical) through the frame's own origin (a knife's
            # handle stays where it is held)
            sym = _axis_rotation(grasps.symmetry.axis, 2 * math.pi * k / n)
            turned = (local[0], quat_mul(sym, local[1]))
            tip_in_obj = compose(turned, pose_from(gp.xyz, gp.rpy))
            pos, quat = compose(obj_pose, tip_in_obj)
            out.append(TipGoal(group, pos, quat, grasps.tol.xyz, grasps.tol.rpy, None, obj,
                               grasps.frame, gp.xyz, gp.rpy, approach, invert(tip_in_obj)))
    return out


def offset_pose(pose: PoseT, offset: Sequence[float], *, backwards: bool = True) -> PoseT:
    """The pose moved along ``offset`` (in its own frame): backwards for a pre-pose
    that the approach then closes, forwards for a retreat."""
    d = -np.asarray(offset, dtype=float) if backwards else np.asarray(offset, dtype=float)
    return compose(pose, as_pose(d))


@dataclass(frozen=True)
class Box:
    """An oriented box in the world, for sweep checks and blame pre-filters."""

    pos: np.ndarray
    quat: np.ndarray
    half: np.ndarray

    def aabb(self) -> tuple[np.ndarray, np.ndarray]:
        r = np.abs(quat_to_matrix(self.quat))
        ext = r @ self.half
        return self.pos - ext, self.pos + ext


def sweep_boxes(world: World, sweeps: Sequence[SweepBox], binding: Binding,
                initiation: PoseT | None = None) -> list[Box]:
    out = []
    for s in sweeps:
        if s.relative_to == "initiation":
            if initiation is None:
                raise EnvelopeError("a sweep relative to the initiation needs its pose")
            base = initiation
        else:
            base = _reference(world, s.relative_to, None, binding)
        pos, quat = compose(base, pose_from(s.xyz, s.rpy))
        out.append(Box(pos, quat, np.asarray(s.box, dtype=float) / 2.0))
    return out


def base_region(skill: Skill) -> BaseRegion | None:
    env = skill.envelope
    return env.initiation.base if env is not None else None

