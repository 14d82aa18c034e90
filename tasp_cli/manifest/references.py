"""Every file a loaded problem depends on, in one list: what a bundle copies and checks.

Why one home: the bundle writer copies exactly these files under ``inputs/``, and the
bundle reader checks that exactly these resolve inside the bundle; two lists would
drift apart, and a file the writer forgot is a bundle that fails far from home.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from tasp_cli.manifest.load import LoadedProblem

#: Skill parameters that name a file (besides any string value with a folder in it).
FILE_PARAMS = frozenset({"weights"})


def _mesh_refs(obj: Any) -> list[str]:
    shapes = [obj.shape] if obj.shape else list(obj.shapes or [])
    for model in (obj.models or {}).values():
        shapes += model.shapes
    for part in obj.parts.values():
        shapes += part.shapes
    return [m for s in shapes if (m := getattr(s, "mesh", None))]


def param_files(params: dict[str, Any], base: Path) -> list[Path]:
    """Files named by skill parameters, resolved against ``base`` (the manifest's
    folder): every ``weights`` that exists there (a bare name that does not is one of
    tasp's shipped files), and every string value with a folder in it."""
    out = []
    for key, value in (params or {}).items():
        if not isinstance(value, str) or not value:
            continue
        path = base / value
        if "/" in value or "\\" in value or (key in FILE_PARAMS and path.exists()):
            out.append(path.resolve())
    return out


def urdf_files(urdf: Path) -> list[Path]:
    """The mesh files a URDF names, resolved as PyBullet does (beside the URDF)."""
    from tasp_cli.manifest.urdf import UrdfError, read_urdf

    try:
        names = read_urdf(urdf).files
    except UrdfError:
        return []
    out = []
    for name in names:
        for prefix in ("file://", "package://"):
            name = name.removeprefix(prefix)
        out.append((urdf.parent / name).resolve())
    return out


def _urdf(path: Path) -> list[tuple[str, Path]]:
    return [("urdf", path), *(("mesh", f) for f in urdf_files(path))]


def input_files(lp: LoadedProblem) -> list[tuple[str, Path]]:
    """(role, absolute path) of every file the plan depends on: problem, manifest,
    URDFs and the meshes they name, meshes, trajectories, weights; each once."""
    files: list[tuple[str, Path]] = [("problem", lp.path.resolve()),
                                     ("manifest", lp.manifest.path.resolve())]
    m, p = lp.manifest.model, lp.model
    files += _urdf(lp.manifest.resolve(m.robot.urdf))
    for skill in m.skills.values():
        impl = skill.implementation
        if impl.trajectory:
            files.append(("trajectory", lp.manifest.resolve(impl.trajectory)))
        files += [("weights", f) for f in param_files(impl.params, lp.manifest.base_dir)]
    for obj in p.objects.values():
        if obj.sim_model:
            files += _urdf(lp.resolve(obj.sim_model.urdf))
        files += [("mesh", lp.resolve(mesh)) for mesh in _mesh_refs(obj)]
    seen: set[Path] = set()
    out = []
    for role, path in files:
        if path not in seen:
            seen.add(path)
            out.append((role, path))
    return out


def load_confined(problem: Path, root: Path, step_params: list[dict[str, Any]]
                  ) -> tuple[LoadedProblem, list[tuple[str, Path]]]:
    """A bundle's copy of a problem and its manifest, loaded confined to the bundle
    folder ``root``: a reference out of it (a manifest, URDF, mesh, trajectory) is
    refused before it is opened. Returns the problem and every (what, path) it and the
    plan's step parameters name, for the bundle to check against what it lists."""
    from tasp_cli.manifest.files import confined_to
    from tasp_cli.manifest.load import load_problem

    with confined_to(root):
        lp = load_problem(problem)
        refs = [(f"{role} {p.name}", p) for role, p in input_files(lp)]
        for i, params in enumerate(step_params):
            refs += [(f"step {i + 1} parameter file", p)
                     for p in param_files(params, lp.manifest.base_dir)]
    return lp, refs
