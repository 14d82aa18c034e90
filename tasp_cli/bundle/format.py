"""The bundle's data model (format version 2), shared by writer, reader and docs/bundle.md.

Why pydantic here too: a bundle travels (copied to a robot's computer, attached to a
CI artifact), so reading one is reading untrusted input: the same strict models
that describe the format also validate it, and a corrupt file is an exit-2 error
naming the file and the field, never a traceback.

Trajectories mirror ROS ``trajectory_msgs/JointTrajectory`` (joint names, per point
positions, velocities, accelerations and time from start) so exporters are a copy.
Version 2 (version 1 had positions and times only, timed without acceleration
limits) adds the velocities and accelerations of every point; a version-1 bundle is
refused with a message to plan it again, since its times do not keep the limits.
Envelope targets are stored both relative to their reference objects (what
execution-time adjustment re-resolves against observed poses) and resolved in the
world frame.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

FORMAT_NAME = "tasp-bundle"
FORMAT_VERSION = 2


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


class TrajectoryPoint(_Model):
    """One point of a segment: the exact state of its timed profile at that instant
    (``accelerations``: of the phase that starts at the point)."""

    positions: list[float]
    velocities: list[float] = Field(description="per joint, rad/s or m/s")
    accelerations: list[float] = Field(description="per joint, rad/s^2 or m/s^2")
    time_from_start: float = Field(ge=0.0, description="seconds from the segment's start")


class Segment(_Model):
    """One part of a CIP: the planned ``head`` motion, the black-box ``skill`` (its
    nominal motion, for pictures and checks only), or the planned ``tail`` motion."""

    kind: Literal["head", "skill", "tail", "navigate"]
    joint_names: list[str]
    points: list[TrajectoryPoint]


class SceneEvent(_Model):
    """A discrete change of the world between segments (after segment ``after``)."""

    after: int = Field(ge=-1, description="index of the segment it follows (-1: before all)")
    kind: Literal["attach", "detach", "model", "release", "move"]
    object: str
    group: str | None = None
    state: str | None = None
    pose_xyz: Vec3 | None = None
    pose_quat: Quat | None = None


class Target(_Model):
    """An envelope target: relative to its reference object and resolved in the world."""

    kind: Literal["base", "tip"]
    group: str | None = None
    relative_to: str
    frame: str | None = None
    tool: tuple[str, str] | None = Field(default=None, description="(object, frame)")
    xyz: Vec3
    rpy: Vec3
    tol_xyz: float
    tol_rpy: float
    world_xyz: Vec3
    world_quat: Quat


class Implementation(_Model):
    class_: str = Field(alias="class")
    sim: str | None = None
    params: dict[str, Any] = Field(default_factory=dict)

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class Step(_Model):
    index: int = Field(ge=0)
    skill: str
    args: list[str]
    implementation: Implementation
    initiation: dict[str, float] = Field(description="joint name -> value at initiation")
    termination: dict[str, float] = Field(description="joint name -> value at termination")
    targets: list[Target] = Field(default_factory=list)
    segments: list[Segment]
    events: list[SceneEvent] = Field(default_factory=list)


class Plan(_Model):
    """plan.json: everything needed to execute, and nothing that varies between runs
    (no timings, no paths of this machine), so it is byte-identical for a given seed."""

    format: Literal["tasp-plan"] = "tasp-plan"
    format_version: Literal[2] = FORMAT_VERSION
    problem: str
    robot: str
    seed: int
    steps: list[Step]
    cost: dict[str, float] = Field(default_factory=dict)
    facts: list[dict[str, Any]] = Field(
        default_factory=list, description="the facts refinement learned (obstruction and "
        "failure facts), each with its provenance: plan, step, reason, sample budget")
    replaced_places: list[dict[str, Any]] = Field(
        default_factory=list, description="navigation steps that stopped elsewhere than "
        "their place's nominal base pose (the next step's base envelope chose the pose): "
        "step, place, nominal, used, by (the skill), nominal_collides (bodies)")


class InputFile(_Model):
    role: Literal["problem", "manifest", "urdf", "mesh", "trajectory", "weights", "other"]
    path: str = Field(description="relative to the bundle, under inputs/")
    original: str = Field(description="relative to the folder holding every input (no "
                          "absolute path, no '..': nothing of the machine it was made on)")
    sha256: str


class BundleInfo(_Model):
    """bundle.json: provenance, settings, status and statistics; ``files`` lists the
    SHA-256 of every other file in the bundle."""

    format: Literal["tasp-bundle"] = FORMAT_NAME
    format_version: Literal[2] = FORMAT_VERSION
    tasp_version: str
    problem: str
    status: Literal["solved", "solved_time_limit"]
    seed: int
    settings: dict[str, Any] = Field(default_factory=dict)
    statistics: dict[str, Any] = Field(default_factory=dict)
    inputs: list[InputFile] = Field(default_factory=list)
    files: dict[str, str] = Field(default_factory=dict, description="path -> sha256")
