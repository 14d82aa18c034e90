"""Packed placements on a shared surface: the free cells of a lattice of the footprint
and its clearance, nearest the arm first, alternate with uniform draws, so equal
objects set down one after another from any side fill the surface (real PyBullet
world, DIRECT)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from tasp_cli.manifest.load import load_problem
from tasp_cli.motion.placement import placement_poses
from tasp_cli.world.scene import World

ROOT = Path(__file__).parents[2]
GAP = 0.01


def _nine_blocks(folder: Path) -> Path:
    """The pr2like packed instance with nine 7 cm blocks for a 27 cm plate (its margin
    0): a lattice of 3 x 3 cells of 8.1 cm holds them all, with 1 cm between."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from benchmarks.gen.packed import write_pr2like

    return write_pr2like(9, folder, seed=0)


def _fill(w: World, blocks: list[str], seed: int, packed: bool) -> int:
    """Set the blocks on the plate one after another, each at the first pose offered
    (the arm's root circling the table, as a robot walking round would), keeping clear
    of the ones set before; how many found a pose."""
    plate = w.object_pose("plate")[0]
    region = ((0.27, 0.27), (0.0, 0.0, 0.001), 0.0)
    rng = np.random.default_rng(seed)
    done: list[str] = []
    for i, b in enumerate(blocks):
        angle = 2.0 * np.pi * i / len(blocks)
        toward = plate + 0.9 * np.array([np.cos(angle), np.sin(angle), 0.0])
        poses = placement_poses(w, "plate", b, rng, 6, region=region,
                                rest_quat=w.object_pose(b)[1],
                                avoid=[w.aabb(o) for o in done],
                                toward=toward if packed else None)
        if not poses:
            return len(done)
        w.set_object_pose(b, poses[0][0], poses[0][1])
        done.append(b)
    return len(done)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_lattice_fills_the_plate_where_uniform_draws_leave_gaps(tmp_path: Path,
                                                                  seed: int) -> None:
    with World.from_problem(load_problem(_nine_blocks(tmp_path))) as w:
        blocks = [f"b{i}" for i in range(1, 10)]
        snap = w.snapshot()
        assert _fill(w, blocks, seed, packed=True) == 9
        w.restore(snap)
        assert _fill(w, blocks, seed, packed=False) < 9
        w.restore(snap)
        _fill(w, blocks, seed, packed=True)
        boxes = [w.aabb(b) for b in blocks]
        for i, (lo, hi) in enumerate(boxes):     # the clearance is kept between all
            for lo2, hi2 in boxes[i + 1:]:
                assert not (np.all(lo[:2] - GAP + 1e-4 < hi2[:2])
                            and np.all(lo2[:2] < hi[:2] + GAP - 1e-4))


def test_lattice_cells_nearest_the_arm_alternate_with_the_draws(tmp_path: Path) -> None:
    with World.from_problem(load_problem(_nine_blocks(tmp_path))) as w:
        plate = w.object_pose("plate")[0]
        region = ((0.27, 0.27), (0.0, 0.0, 0.001), 0.0)
        rest = w.object_pose("b1")[1]
        toward = plate + np.array([-0.9, 0.01, 0.0])
        n = 6
        poses = placement_poses(w, "plate", "b1", np.random.default_rng(4), n, region=region,
                                rest_quat=rest, toward=toward)
        again = placement_poses(w, "plate", "b1", np.random.default_rng(4), n, region=region,
                                rest_quat=rest, toward=toward)
        assert [p[0].tolist() for p in poses] == [p[0].tolist() for p in again]
        cells = (-0.081, 0.0, 0.081)

        def on_lattice(pos: np.ndarray) -> bool:
            return all(min(abs(pos[i] - plate[i] - c) for c in cells) < 1e-6 for i in (0, 1))

        assert len(poses) == 2 * n
        assert [on_lattice(p[0]) for p in poses] == [True, False] * n
        lattice = poses[0::2]
        dist = [float(np.hypot(*(p[0][:2] - toward[:2]))) for p in lattice]
        assert dist == sorted(dist)
        # the nearest cell is on the side of the arm, in its row
        assert abs(lattice[0][0][0] - (plate[0] - 0.081)) < 1e-6
        assert abs(lattice[0][0][1] - plate[1]) < 1e-6
