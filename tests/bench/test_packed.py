"""packed_blocks and the `packed` family (issue 7), end to end with the real planner,
Fast Downward, OMPL and PyBullet: every block ends on the plate, no two overlap, and
the generator writes valid, deterministic instances."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from tasp_cli.manifest.load import load_problem
from tasp_cli.refine.run import PlanRequest, run
from tasp_cli.refine.settings import RefineSettings

ROOT = Path(__file__).parents[2]
# loaded by path: `benchmarks` is not an installed package, and pytest need not run
# from the repository's root
_SPEC = importlib.util.spec_from_file_location("packed_gen", ROOT / "benchmarks" / "gen" /
                                               "packed.py")
assert _SPEC is not None and _SPEC.loader is not None
packed = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(packed)
PACKED_BLOCKS = ROOT / "problems" / "bench" / "packed_blocks.yaml"
BLOCK = 0.07


def final_poses(bundle: Path) -> dict[str, tuple[np.ndarray, float]]:
    """Each block's last detach pose in the bundle: (xyz, yaw)."""
    doc = json.loads((bundle / "plan.json").read_text())
    out: dict[str, tuple[np.ndarray, float]] = {}
    for step in doc["steps"]:
        for ev in step["events"]:
            if ev["kind"] == "detach":
                x, y, z, w = ev["pose_quat"]
                yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
                out[ev["object"]] = (np.array(ev["pose_xyz"]), yaw)
    return out


def check_packed(problem: Path, bundle: Path, blocks: list[str], plate_side: float) -> None:
    poses = final_poses(bundle)
    assert sorted(poses) == sorted(blocks)
    half = plate_side / 2
    for name, (xyz, yaw) in poses.items():
        # on the plate (its top at 0.74 m), inside it, upright, a quarter-turn yaw
        assert abs(xyz[2] - 0.741) < 2e-3, (name, xyz)
        assert abs(xyz[0]) + BLOCK / 2 <= half + 5e-3 and abs(xyz[1]) + BLOCK / 2 <= half + 5e-3
        assert abs(math.remainder(yaw, math.pi / 2)) < 0.06, (name, yaw)
    names = sorted(poses)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            d = np.abs(poses[a][0][:2] - poses[b][0][:2])
            assert d.max() >= BLOCK - 1e-3, f"{a} and {b} overlap: {d}"


def test_packed_blocks_plans_every_block_onto_the_plate(tmp_path: Path) -> None:
    lp = load_problem(PACKED_BLOCKS)
    assert sorted(o for o in lp.model.objects if o.startswith("b")) == [
        "b1", "b2", "b3", "b4", "b5"]
    report = run(PlanRequest(problem=PACKED_BLOCKS, out=tmp_path / "pb",
                             settings=RefineSettings(seed=4)))
    skills = [s["skill"] for s in report.summary["plan"]]
    assert skills.count("Pick") == 5 and skills.count("Place") == 5
    check_packed(PACKED_BLOCKS, report.bundle, ["b1", "b2", "b3", "b4", "b5"], 0.27)


def test_generator_is_deterministic_and_valid(tmp_path: Path) -> None:
    assert tuple(range(1, 9)) == packed.SIZES and packed.SIZE_OFFSET == 0
    assert set(packed.QUICK_SIZES) <= set(packed.SIZES)
    sides = [packed.plate_side(m) for m in packed.SIZES]
    assert sides == sorted(sides) and sides[4] == 0.27
    for size in (1, 5, 8):
        a, b = tmp_path / f"a{size}", tmp_path / f"b{size}"
        a.mkdir()
        b.mkdir()
        pa, pb = packed.write(size, a), packed.write(size, b)
        assert pa.read_bytes() == pb.read_bytes()
        lp = load_problem(pa)                       # raises on any diagnostic
        blocks = [o for o in lp.model.objects if o.startswith("b")]
        assert len(blocks) == size
        xy = [lp.model.objects[o].pose.xyz[:2] for o in blocks]
        for i in range(size):
            for j in range(i + 1, size):
                gap = max(abs(xy[i][0] - xy[j][0]), abs(xy[i][1] - xy[j][1])) - BLOCK
                assert gap >= 0.05 - 1e-9
    with pytest.raises(ValueError):
        packed.write(9, tmp_path)


def test_smallest_generated_instance_plans(tmp_path: Path) -> None:
    problem = packed.write(1, tmp_path)
    report = run(PlanRequest(problem=problem, out=tmp_path / "out",
                             settings=RefineSettings(seed=0)))
    check_packed(problem, report.bundle, ["b1"], packed.plate_side(1))
