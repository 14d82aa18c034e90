"""Placement sampling around the objects already standing on a surface (the core
change packed_blocks needed): draws that would hit them are skipped, a full surface
yields no placement, and without obstacles the draws are what they always were."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tasp_cli.manifest.load import load_problem
from tasp_cli.motion.placement import placement_poses
from tasp_cli.world.scene import World

PACKED_BLOCKS = Path(__file__).parents[2] / "problems" / "bench" / "packed_blocks.yaml"
REGION = ((0.27, 0.27), (0.0, 0.0, 0.01), 0.005)


def test_placements_keep_clear_of_standing_objects() -> None:
    with World.from_problem(load_problem(PACKED_BLOCKS)) as w:
        w.set_object_pose("b3", [0.0, 0.0, 0.741], [0.0, 0.0, 0.0, 1.0])
        rest = w.object_pose("b1")[1]
        plain = placement_poses(w, "plate", "b1", np.random.default_rng(7), 12,
                                region=REGION, rest_quat=rest)
        again = placement_poses(w, "plate", "b1", np.random.default_rng(7), 12,
                                region=REGION, rest_quat=rest, avoid=[])
        assert [p[0].tolist() for p in plain] == [p[0].tolist() for p in again]
        hit = [p for p in plain if np.all(np.abs(p[0][:2]) < 0.07 + 0.01)]
        assert hit, "the draws should include some on the block at the centre"
        clear = placement_poses(w, "plate", "b1", np.random.default_rng(7), 12,
                                region=REGION, rest_quat=rest, avoid=[w.aabb("b3")])
        assert len(clear) == 12
        for pos, _ in clear:
            assert np.max(np.abs(pos[:2])) >= 0.07 + 0.01 - 1e-9
        full = placement_poses(w, "plate", "b1", np.random.default_rng(7), 12,
                               region=REGION, rest_quat=rest,
                               avoid=[(np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 2.0]))])
        assert full == []
