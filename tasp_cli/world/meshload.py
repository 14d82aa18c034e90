"""The one way tasp reads a mesh file: checked header first, then trimesh, then sanity.

Why one guarded loader: every mesh failure must be an error naming the file (exit 2),
never a trimesh exception (exit 1), a hang or a memory blow-up. ``manifest/meshcheck.py``
caps the size and checks the header's counts against the file size before anything is
parsed; trimesh then reads the file as the format its content showed (never guessing
from the name alone), from an open file with no resolver, so an OBJ's ``mtllib`` or a
texture path never makes it open another file; last, the result must be a finite,
bounded, non-flat triangle mesh, since its convex hull is what collision checks use.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np

from tasp_cli.manifest.files import file_error
from tasp_cli.manifest.meshcheck import MeshError, inspect_mesh

#: Mesh coordinates beyond this many metres (after scaling) are refused, as the models'
#: coordinates are (docs/manifest.md).
MAX_COORD = 1.0e4


def load_mesh(path: Path, scale: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> Any:
    """A scaled ``trimesh.Trimesh`` whose convex hull exists; InputError otherwise."""
    try:
        info = inspect_mesh(path)
    except MeshError as exc:
        raise file_error(path, "bad-mesh", str(exc)) from None
    except OSError as exc:
        raise file_error(path, "unreadable", f"cannot read mesh: {exc.strerror}") from None
    import trimesh

    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        try:
            with open(path, "rb") as fh:  # unprocessed: processing drops NaN vertices
                mesh = trimesh.load(fh, file_type=info.format, force="mesh", process=False)
        except Exception as exc:  # a library parser on hostile bytes: the file's failure
            raise file_error(path, "bad-mesh", f"cannot read the {info.format.upper()} "
                             f"mesh: {type(exc).__name__}: {exc}") from None
        _check_vertices(path, mesh, trimesh, scale)
        mesh.apply_scale(np.asarray(scale, dtype=float))
        mesh.process()
        try:
            hull = mesh.convex_hull
            ok = len(hull.faces) >= 4 and float(hull.volume) > 0.0
        except Exception:  # qhull refuses flat or degenerate point sets
            ok = False
    if not ok:
        raise file_error(path, "bad-mesh", "the mesh is flat or degenerate: its convex "
                         "hull (what collision checks use) has no volume")
    return mesh


def _check_vertices(path: Path, mesh: Any, trimesh: Any, scale: Any) -> None:
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise file_error(path, "bad-mesh", "the file holds no triangle faces")
    verts = np.asarray(mesh.vertices, dtype=float)
    if not np.isfinite(verts).all():
        raise file_error(path, "bad-mesh", "a vertex coordinate is not a finite number")
    extent = float(np.abs(verts * np.asarray(scale, dtype=float)).max())
    if extent > MAX_COORD:
        raise file_error(path, "bad-mesh", f"a vertex lies {extent:g} m from the mesh "
                         f"origin (after scaling), beyond the {MAX_COORD:g} m tasp accepts")
