"""The world's visual geometry as plain data, for pictures drawn outside PyBullet.

Why here: a viewer (``tasp view``) must draw the robot where the planner put it, so the
link poses come from the same PyBullet forward kinematics the planner checked, read
through this module (the one place outside the world that would otherwise need raw
PyBullet calls). Shapes are described once (type, size, local frame, colour); poses are
sampled as often as the caller likes.

- A robot *node* is one URDF link with visuals, posed at the link's centre-of-mass frame
  (PyBullet gives visual frames relative to it); its shapes carry their local frames.
- An object node is one object (one per static model for articulated objects), posed at
  the object's frame; its shapes are the manifest's, in the object's frame. A static
  model that is not the current one is hidden (the world parks it below the floor).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tasp_cli.manifest.common import BoxShape, CylinderShape, MeshShape, SphereShape
from tasp_cli.world._pb import p
from tasp_cli.world.geometry import DEFAULT_RGBA
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import rpy_to_quat


@dataclass
class VisualShape:
    """``kind`` box (``size`` full extents), sphere (``radius``), cylinder and capsule
    (``radius``, ``length`` along local z), or mesh (index into the mesh table)."""

    kind: str
    local: list[float]          # x, y, z, qx, qy, qz, qw in the node's frame
    rgba: list[float]
    size: list[float] | None = None
    radius: float | None = None
    length: float | None = None
    mesh: int | None = None

    def to_json(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if v is not None}


@dataclass
class VisualNode:
    owner: str                  # the robot's name or an object's
    name: str                   # link name, or object[.model]
    shapes: list[VisualShape] = field(default_factory=list)
    model: str | None = None    # the static model this node draws (articulated objects)


@dataclass
class Visuals:
    nodes: list[VisualNode]
    #: (vertices (n, 3) float32, faces (m, 3) uint32) per mesh, in the mesh's own frame
    meshes: list[tuple[np.ndarray, np.ndarray]]


_PB_KIND = {p.GEOM_BOX: "box", p.GEOM_SPHERE: "sphere", p.GEOM_CYLINDER: "cylinder",
            p.GEOM_CAPSULE: "capsule", p.GEOM_MESH: "mesh"}


def describe(world: World) -> Visuals:
    """Every node of the world that has something to draw: robot links, then objects."""
    meshes: list[tuple[np.ndarray, np.ndarray]] = []
    nodes = _robot_nodes(world, meshes) + _object_nodes(world, meshes)
    return Visuals(nodes, meshes)


def _robot_nodes(world: World, meshes: list[tuple[np.ndarray, np.ndarray]]
                 ) -> list[VisualNode]:
    from tasp_cli.world.meshload import load_mesh

    rb = world.rb
    by_link: dict[int, VisualNode] = {}
    for v in p.getVisualShapeData(world.robot, physicsClientId=world.client):
        link, kind, dims, fname = v[1], _PB_KIND.get(v[2]), v[3], v[4]
        if kind is None:
            continue
        node = by_link.setdefault(link, VisualNode(world.robot_name, rb.link_name[link]))
        shape = VisualShape(kind, [*v[5], *v[6]], [float(c) for c in v[7]])
        if kind == "box":
            shape.size = [float(d) for d in dims[:3]]
        elif kind == "sphere":
            shape.radius = float(dims[0])
        elif kind in ("cylinder", "capsule"):
            shape.length, shape.radius = float(dims[0]), float(dims[1])
        else:
            if not fname:
                continue
            from pathlib import Path

            mesh = load_mesh(Path(fname.decode()), tuple(float(d) for d in dims[:3]))
            shape.mesh = _add_mesh(meshes, mesh)
        node.shapes.append(shape)
    return [by_link[k] for k in sorted(by_link)]


def _object_nodes(world: World, meshes: list[tuple[np.ndarray, np.ndarray]]
                  ) -> list[VisualNode]:
    from tasp_cli.world.geometry import MeshCache

    loader = MeshCache(world.problem.resolve)
    out = []
    for name, obj in world.scene.by_name.items():
        spec = obj.spec
        if spec.models is not None:
            sets = {m: list(model.shapes) for m, model in spec.models.items()}
        else:
            sets = {"": [spec.shape] if spec.shape is not None else list(spec.shapes or [])}
        for model, shapes in sets.items():
            node = VisualNode(name, f"{name}.{model}" if model else name,
                              model=model or None)
            node.shapes = [_manifest_shape(s, loader, meshes) for s in shapes]
            out.append(node)
    return out


def _manifest_shape(s: Any, loader: Any, meshes: list[tuple[np.ndarray, np.ndarray]]
                    ) -> VisualShape:
    rgba = [float(c) for c in (s.color if s.color is not None else DEFAULT_RGBA)]
    local = [*map(float, s.xyz), *rpy_to_quat(s.rpy).tolist()]
    if isinstance(s, BoxShape):
        return VisualShape("box", local, rgba, size=[float(x) for x in s.box])
    if isinstance(s, CylinderShape):
        return VisualShape("cylinder", local, rgba, radius=float(s.cylinder.radius),
                           length=float(s.cylinder.length))
    if isinstance(s, SphereShape):
        return VisualShape("sphere", local, rgba, radius=float(s.sphere))
    assert isinstance(s, MeshShape)
    return VisualShape("mesh", local, rgba, mesh=_add_mesh(meshes, loader.get(s)))


def _add_mesh(meshes: list[tuple[np.ndarray, np.ndarray]], mesh: Any) -> int:
    meshes.append((np.asarray(mesh.vertices, dtype=np.float32),
                   np.asarray(mesh.faces, dtype=np.uint32)))
    return len(meshes) - 1


def node_poses(world: World, nodes: list[VisualNode]) -> tuple[np.ndarray, np.ndarray]:
    """Each node's world pose now (n, 7: xyz, xyzw) and whether it is shown (n,)."""
    cid, robot = world.client, world.robot
    rb = world.rb
    out = np.zeros((len(nodes), 7))
    shown = np.ones(len(nodes), dtype=bool)
    links = {name: k for k, name in rb.link_name.items()}
    for i, node in enumerate(nodes):
        if node.owner == world.robot_name:
            k = links.get(node.name, -1)
            if k < 0:
                pos, quat = p.getBasePositionAndOrientation(robot, physicsClientId=cid)
            else:
                s = p.getLinkState(robot, k, computeForwardKinematics=1, physicsClientId=cid)
                pos, quat = s[0], s[1]
            out[i] = [*pos, *quat]
            continue
        if node.model is not None and world.model_of(node.owner) != node.model:
            shown[i] = False
            out[i, 6] = 1.0
            continue
        pos, quat = world.object_pose(node.owner)
        out[i] = [*pos, *quat]
    return out, shown
