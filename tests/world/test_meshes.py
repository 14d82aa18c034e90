"""Hostile mesh files: each is an error naming the file (exit 2) from `tasp validate`
(what the header shows) or `tasp plan` (what only parsing shows), never exit 1.

The fixtures are generated here, small: a header claiming 50 million triangles, a
truncated STL, a PNG named .obj, non-UTF-8 ASCII STL, faces naming missing vertices,
flat, NaN and 1e308 meshes, a PLY declaring a billion vertices, an unknown format.
"""

from __future__ import annotations

import os
import struct
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from tasp_cli.cli import _run
from tasp_cli.errors import InputError
from tasp_cli.manifest.meshcheck import inspect_mesh
from tasp_cli.world.meshload import load_mesh

REPO = Path(__file__).resolve().parents[2]
KUKA = REPO / "problems" / "bench" / "kuka_cook.yaml"
RADISH = "shape: {box: [0.06, 0.06, 0.2], color: [0.8, 0.2, 0.5, 1]}"

CUBE_V = [(x, y, z) for x in (0, 0.05) for y in (0, 0.05) for z in (0, 0.1)]
CUBE_F = [(1, 2, 4), (1, 4, 3), (5, 7, 8), (5, 8, 6), (1, 5, 6), (1, 6, 2),
          (3, 4, 8), (3, 8, 7), (1, 3, 7), (1, 7, 5), (2, 6, 8), (2, 8, 4)]


def _obj(verts: list[tuple[float, float, float]], faces: list[tuple[int, ...]],
         extra: str = "") -> str:
    return extra + "".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in verts) + \
        "".join("f " + " ".join(map(str, f)) + "\n" for f in faces)


def _binary_stl(n_declared: int, n_written: int) -> bytes:
    tri = struct.pack("<12fH", *([0.0] * 3), 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0)
    return b"\0" * 80 + struct.pack("<I", n_declared) + tri * n_written


def _ascii_stl(name: str = "cube") -> bytes:
    out = [f"solid {name}"]
    for f in CUBE_F:
        out.append(" facet normal 0 0 0\n  outer loop")
        out += [f"   vertex {' '.join(map(repr, CUBE_V[i - 1]))}" for i in f]
        out.append("  endloop\n endfacet")
    return ("\n".join([*out, f"endsolid {name}"]) + "\n").encode()


GOOD: dict[str, Callable[[], bytes]] = {
    "cube.obj": lambda: _obj(CUBE_V, CUBE_F).encode(),
    "cube-ascii.stl": _ascii_stl,
    "cube-with-mtllib.obj": lambda: _obj(CUBE_V, CUBE_F, "mtllib ../../../etc/x.mtl\n"
                                         ).encode(),
}

#: name -> (bytes, found by validate from the header alone)
HOSTILE: dict[str, tuple[Callable[[], bytes], bool]] = {
    "claims-50M.stl": (lambda: _binary_stl(50_000_000, 2), True),
    "truncated.stl": (lambda: _binary_stl(12, 11), True),
    "short.stl": (lambda: b"\0" * 40, True),
    "png.obj": (lambda: b"\x89PNG\r\n\x1a\n" + b"\0" * 64, True),
    "random.stl": (lambda: bytes(range(256)) * 3, True),
    "latin1-ascii.stl": (lambda: _ascii_stl("caf").replace(b"solid caf", b"solid caf\xe9"),
                         True),
    "facets-without-vertices.stl": (lambda: b"solid x\n facet normal 0 0 1\nendsolid x\n",
                                    True),
    "missing-vertex.obj": (lambda: _obj(CUBE_V, [*CUBE_F, (1, 2, 99)]).encode(), True),
    "no-faces.obj": (lambda: _obj(CUBE_V, []).encode(), True),
    "nul.obj": (lambda: _obj(CUBE_V, CUBE_F).encode() + b"\0", True),
    "billion.ply": (lambda: b"ply\nformat binary_little_endian 1.0\nelement vertex "
                    b"1000000000\nproperty float x\nproperty float y\nproperty float z\n"
                    b"end_header\n" + b"\0" * 36, True),
    "model.dae": (lambda: b"<?xml version='1.0'?><COLLADA/>", True),
    "empty.obj": (lambda: b"", True),
    "flat.obj": (lambda: _obj([(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0)],
                              [(1, 2, 3), (2, 4, 3)]).encode(), False),
    "nan.obj": (lambda: _obj([*CUBE_V[:-1], (float("nan"), 0, 0)], CUBE_F).encode(),
                False),
    "huge.obj": (lambda: _obj([*CUBE_V[:-1], (1e308, 1e308, 1e308)], CUBE_F).encode(),
                 False),
}


def _problem(tmp: Path, mesh_name: str, data: bytes) -> Path:
    (tmp / mesh_name).write_bytes(data)
    text = KUKA.read_text().replace(
        "manifest: ../../manifests/bench/kuka_cook.yaml",
        f"manifest: {os.path.relpath(REPO / 'manifests/bench/kuka_cook.yaml', tmp)}")
    problem = tmp / "problem.yaml"
    problem.write_text(text.replace(RADISH, f"shape: {{mesh: {mesh_name}}}"))
    return problem


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_mesh_is_a_located_error(tmp_path: Path, name: str,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    make, by_header = HOSTILE[name]
    problem = _problem(tmp_path, name, make())
    code = _run(["validate", str(problem)])
    err = capsys.readouterr().err
    if by_header:
        assert code == 2, err
        line = next(ln for ln in err.splitlines() if "mesh file" in ln)
        assert f"{problem.name}:" in line and "error" in line       # file:line:col: error
        assert line.split(":")[1].isdigit()
    else:
        assert code == 0, err
    with pytest.raises(InputError) as exc:
        load_mesh(tmp_path / name)
    assert exc.value.diagnostics[0].code in ("bad-mesh", "unreadable"), exc.value


@pytest.mark.slow
@pytest.mark.parametrize("name", ["flat.obj", "nan.obj", "huge.obj", "claims-50M.stl"])
def test_plan_with_a_hostile_mesh_exits_2(tmp_path: Path, name: str,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    problem = _problem(tmp_path, name, HOSTILE[name][0]())
    assert _run(["plan", str(problem), "-o", str(tmp_path / "out")]) == 2
    assert name in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_mesh_size_cap_is_checked_before_reading(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "big.obj").write_bytes(_obj(CUBE_V, CUBE_F).encode() * 50)
    monkeypatch.setenv("TASP_MAX_MESH_BYTES", "1000")
    opened: list[str] = []

    def hook(event: str, args: tuple[object, ...]) -> None:
        if event == "open" and str(args[0]).endswith("big.obj"):
            opened.append(str(args[0]))
    sys.addaudithook(hook)
    with pytest.raises(InputError, match="limit"):
        load_mesh(tmp_path / "big.obj")
    assert opened == []


@pytest.mark.parametrize("name", sorted(GOOD))
def test_good_meshes_load_and_validate(tmp_path: Path, name: str) -> None:
    problem = _problem(tmp_path, name, GOOD[name]())
    assert _run(["validate", str(problem)]) == 0
    info = inspect_mesh(tmp_path / name)
    mesh = load_mesh(tmp_path / name)
    assert len(mesh.faces) == 12 and info.faces == 12
    assert abs(mesh.convex_hull.volume - 0.05 * 0.05 * 0.1) < 1e-9


@pytest.mark.parametrize("suffix", [".ply", ".off"])
def test_ply_and_off_load(tmp_path: Path, suffix: str) -> None:
    import trimesh

    path = tmp_path / f"cube{suffix}"
    trimesh.Trimesh(vertices=CUBE_V, faces=[[i - 1 for i in f] for f in CUBE_F]).export(path)
    assert inspect_mesh(path).faces == 12
    assert abs(load_mesh(path).convex_hull.volume - 0.05 * 0.05 * 0.1) < 1e-9


def test_binary_stl_counts_and_scale(tmp_path: Path) -> None:
    path = tmp_path / "cube.stl"
    import trimesh

    trimesh.Trimesh(vertices=CUBE_V, faces=[[i - 1 for i in f] for f in CUBE_F]).export(path)
    info = inspect_mesh(path)
    assert (info.format, info.encoding, info.faces) == ("stl", "binary", 12)
    scaled = load_mesh(path, (2.0, 2.0, 2.0))
    assert abs(scaled.convex_hull.volume - 8 * 0.05 * 0.05 * 0.1) < 1e-9
