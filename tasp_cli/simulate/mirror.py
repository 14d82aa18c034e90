"""Kinematic worlds kept in step with observations, and collision checks of motions.

The runner keeps two planning worlds (``tasp_cli.world.World``) beside the physics:

- the *belief*: the problem as planned (padding included), synced with what the robot
  observes; execution-time adjustment re-resolves targets and re-plans in it;
- the *mirror*: the same world without padding, synced with the true state; every
  executed motion is checked in it the way ``tasp inspect`` checks a bundle (a step may
  touch only the objects it names and what the robot holds), so a tampered trajectory
  fails naming what it hits. Bodies only the physics has (an articulated sim model, a
  released lid) are checked in the physics world instead.

Why reuse the planning world: its allowed-collision matrix (adjacent links, the
ground under the base, objects on their supports), its blame names and its static
models are exactly what the plan was checked against.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from tasp_cli.manifest.load import LoadedManifest, LoadedProblem
from tasp_cli.simulate.observation import Observation
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import PoseT


def unpadded(lp: LoadedProblem) -> LoadedProblem:
    """The problem with every padding at zero: real geometry for execution checks."""
    m = lp.manifest.model
    robot = m.robot.model_copy(update={"padding": 0.0})
    manifest = LoadedManifest(m.model_copy(update={"robot": robot}), lp.manifest.doc)
    objects = {n: o.model_copy(update={"padding": 0.0}) for n, o in lp.model.objects.items()}
    problem = lp.model.model_copy(update={"objects": objects})
    return dataclasses.replace(lp, model=problem, manifest=manifest)


def _same(a: PoseT, b: PoseT, tol: float = 1e-9) -> bool:
    return bool(np.allclose(a[0], b[0], atol=tol) and np.allclose(a[1], b[1], atol=tol))


def sync(world: World, obs: Observation) -> None:
    """Make a kinematic world show the observation (joints, poses, models, grasps)."""
    names = set(world.object_names())
    attached = world.attached()
    for obj, group in attached.items():
        want = obs.held.get(obj)
        if want is None or want[0] != group or not _same(world.grasp_of(obj), want[1]):
            world.detach(obj)
    for obj, state in obs.models.items():
        if obj in names and world.model_of(obj) != state:
            world.set_model(obj, state)
    for obj, pose in obs.poses.items():
        if obj in names and obj not in world.attached() and not _same(world.object_pose(obj),
                                                                       pose):
            world.set_object_pose(obj, pose[0], pose[1])
    world.set_positions(list(obs.joints), list(obs.joints.values()))
    for obj, (group, local) in obs.held.items():
        if obj in names and obj not in world.attached():
            world.attach(obj, group, local)
