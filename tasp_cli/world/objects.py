"""World objects: poses resolved through ``relative_to`` and frames, static models.

Why a registry apart from the World: poses, anchors and model switches are plain
bookkeeping with a few PyBullet calls, and the World's public methods stay thin.

- An object keeps a Python mirror of its world pose, so a snapshot reads no PyBullet
  state and a restore touches only what changed.
- An object whose pose is ``relative_to`` another object keeps that *anchor* until it
  is moved, attached or placed: when the parent moves or switches static model, the
  object is re-posed in the parent's (new) frame, so the eraser rides out with the
  drawer.
- Articulated objects have one body per static model, all created once. The inactive
  ones are in no collision group *and* parked far below the floor (Bullet has no
  neutral pair state, see filters.py, and pictures should not show them), so a switch
  is two pose resets and two group changes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tasp_cli.manifest.poses import Resolver, frames_of, shapes_of
from tasp_cli.manifest.problem import Frame, WorldObject
from tasp_cli.world._pb import p
from tasp_cli.world.filters import ROLE_HELD, ROLE_NONE, ROLE_WORLD, set_role
from tasp_cli.world.geometry import BodyBuilder, BodyGeometry, world_aabb
from tasp_cli.world.transforms import ARRAYS, Array, PoseT, compose, pose_from

PARK_Z = -1000.0


@dataclass(frozen=True)
class Anchor:
    """Where an object sits relative to its parent: in ``frame`` (of the parent's current
    static model) or in the parent's own frame when ``frame`` is None."""

    parent: str
    frame: str | None
    local: tuple[tuple[float, ...], tuple[float, ...]]


@dataclass
class WorldObj:
    name: str
    spec: WorldObject
    bodies: dict[str, BodyGeometry]       # static model name ('' for plain) -> body
    model: str
    pos: Array = field(default_factory=lambda: np.zeros(3))
    quat: Array = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))
    anchor: Anchor | None = None
    held: bool = False

    @property
    def geometry(self) -> BodyGeometry:
        return self.bodies[self.model]

    @property
    def body(self) -> int:
        return self.bodies[self.model].body

    @property
    def articulated(self) -> bool:
        return self.spec.models is not None

    @property
    def candidate(self) -> bool:
        """Some skill can change it: movable or articulated (a blame candidate)."""
        return self.spec.movable or self.articulated

    def frames(self) -> dict[str, Frame]:
        return frames_of(self.spec, self.model)

    def link_label(self, link: int) -> str:
        shape = f"shape{link + 1}"
        return f"{self.model}.{shape}" if self.articulated else shape


class Objects:
    """All world objects of one client, in problem order."""

    def __init__(self, cid: int, builder: BodyBuilder, specs: dict[str, WorldObject],
                 robot_padding: float) -> None:
        self.cid = cid
        self.by_name: dict[str, WorldObj] = {}
        self.by_body: dict[int, WorldObj] = {}
        self._specs = specs
        self._poses = Resolver(specs, ARRAYS)
        self._park = 0
        for name in specs:
            self._create(name, builder, robot_padding)

    # ------------------------------------------------------------------ build
    def _create(self, name: str, builder: BodyBuilder, robot_padding: float) -> WorldObj:
        if name in self.by_name:
            return self.by_name[name]
        spec = self._specs[name]
        rel = spec.pose.relative_to
        anchor = None
        if rel != "world":
            self._create(rel, builder, robot_padding)   # parents first: body ids in order
            local = self._poses.local(name)
            anchor = Anchor(rel, spec.pose.frame, (tuple(local[0]), tuple(local[1])))
        pose = self._poses.pose(name)
        # Robot padding grows fixed geometry (Minkowski-equivalent for robot clearance);
        # movable objects join the robot when held, so they carry only their own.
        pad = spec.padding + (0.0 if spec.movable else robot_padding)
        if spec.models is not None:
            shape_sets = {m: shapes_of(spec, m) for m in spec.models}
            model = str(spec.state)
        else:
            shape_sets = {"": shapes_of(spec)}
            model = ""
        bodies = {m: builder.build(shapes, pad, pose[0], pose[1])
                  for m, shapes in shape_sets.items()}
        obj = WorldObj(name, spec, bodies, model, pose[0], pose[1], anchor)
        self.by_name[name] = obj
        for geo in bodies.values():
            self.by_body[geo.body] = obj
        for m, geo in bodies.items():
            if m == model:
                set_role(self.cid, geo.body, geo.n_shapes, ROLE_WORLD)
            else:
                self._park_body(geo)
        return obj

    def _park_body(self, geo: BodyGeometry) -> None:
        self._park += 1
        set_role(self.cid, geo.body, geo.n_shapes, ROLE_NONE)
        p.resetBasePositionAndOrientation(geo.body, [0.0, 10.0 * self._park, PARK_Z],
                                          [0, 0, 0, 1], physicsClientId=self.cid)

    # ------------------------------------------------------------------ poses
    def get(self, name: str) -> WorldObj:
        try:
            return self.by_name[name]
        except KeyError:
            from tasp_cli.errors import did_you_mean

            raise KeyError(f"no object '{name}' in this world"
                           f"{did_you_mean(name, self.by_name)}") from None

    def frame_local(self, obj: WorldObj, frame: str) -> PoseT:
        """A named frame in the object's own frame (its current static model first)."""
        frames = obj.frames()
        if frame not in frames:
            raise KeyError(f"object '{obj.name}'" + (f" in static model '{obj.model}'"
                           if obj.articulated else "") + f" has no frame '{frame}' (frames: "
                           f"{', '.join(frames) or 'none'})")
        f = frames[frame]
        return pose_from(f.xyz, f.rpy)

    def frame_pose(self, obj: WorldObj, frame: str) -> PoseT:
        return compose((obj.pos, obj.quat), self.frame_local(obj, frame))

    def _anchored_pose(self, parent: WorldObj, anchor: Anchor) -> PoseT:
        """Where ``anchor`` puts its object with the parent where it is now (the
        resolver's rule, on the parent's current pose and static model)."""
        base = (parent.pos, parent.quat)
        if anchor.frame is not None:
            base = self.frame_pose(parent, anchor.frame)
        return ARRAYS.anchored(base, anchor.local)

    def place(self, obj: WorldObj, pos: Array, quat: Array) -> None:
        """Move the object's current body (no dependents; see :meth:`repose_dependents`)."""
        obj.pos, obj.quat = np.array(pos, dtype=float), np.array(quat, dtype=float)
        p.resetBasePositionAndOrientation(obj.body, obj.pos.tolist(), obj.quat.tolist(),
                                          physicsClientId=self.cid)

    def repose_dependents(self, parent: WorldObj) -> None:
        """Objects anchored to ``parent`` follow it (recursively); a frame that the
        parent's current model lacks leaves the object where it is."""
        for obj in self.by_name.values():
            a = obj.anchor
            if a is None or a.parent != parent.name or obj.held:
                continue
            if a.frame is not None and a.frame not in parent.frames():
                continue
            self.place(obj, *self._anchored_pose(parent, a))
            self.repose_dependents(obj)

    def sync_pose(self, obj: WorldObj) -> None:
        """Read a held object's pose back into the mirror (it moved with the tip)."""
        pos, quat = p.getBasePositionAndOrientation(obj.body, physicsClientId=self.cid)
        obj.pos, obj.quat = np.array(pos), np.array(quat)

    # ------------------------------------------------------------------ models
    def switch(self, obj: WorldObj, state: str) -> None:
        """Make ``state`` the current static model (no dependents)."""
        if obj.spec.models is None:
            raise ValueError(f"object '{obj.name}' is not articulated (it has no static models)")
        if state not in obj.spec.models:
            raise KeyError(f"object '{obj.name}' has no static model '{state}' (models: "
                           f"{', '.join(obj.spec.models)})")
        if state == obj.model:
            return
        if obj.held:
            self.sync_pose(obj)
        old = obj.geometry
        obj.model = state
        new = obj.geometry
        set_role(self.cid, new.body, new.n_shapes, ROLE_HELD if obj.held else ROLE_WORLD)
        p.resetBasePositionAndOrientation(new.body, obj.pos.tolist(), obj.quat.tolist(),
                                          physicsClientId=self.cid)
        self._park_body(old)

    def aabb(self, obj: WorldObj, model: str | None = None) -> tuple[Array, Array]:
        """World AABB of the current body (from Bullet) or of another static model
        (computed from its local box at the object's pose)."""
        if model is None or model == obj.model:
            if obj.held:
                self.sync_pose(obj)
            geo = obj.geometry
            boxes = [p.getAABB(geo.body, k, physicsClientId=self.cid)
                     for k in range(-1, geo.n_shapes - 1)]
            return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
        geo = obj.bodies[model]
        return world_aabb(geo.local_lo, geo.local_hi, obj.pos, obj.quat)
