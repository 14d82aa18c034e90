"""Which contacts a placement may make (refine/cip.py ``allowed_contacts``): the held
object on its surface and on what that surface stands on (a thin plate's table, whose
padding reaches through the plate), never on what stands on the surface beside it
(real PyBullet world, DIRECT)."""

from __future__ import annotations

import sys
from pathlib import Path

from tasp_cli.manifest.load import load_problem
from tasp_cli.refine.cip import allowed_contacts
from tasp_cli.world.scene import World

ROOT = Path(__file__).parents[2]


def _pr2like(folder: Path) -> Path:
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from benchmarks.gen.packed import write_pr2like

    return write_pr2like(3, folder, seed=0)


def test_a_block_set_on_a_thin_plate_may_touch_the_table_not_its_neighbour(
        tmp_path: Path) -> None:
    lp = load_problem(_pr2like(tmp_path))
    place = lp.manifest.model.skills["Place"]
    binding = {"$obj": "b1", "$dst": "plate", "$at": "at_plate"}
    with World.from_problem(lp) as w:
        plate = w.object_pose("plate")[0]
        w.set_object_pose("b2", [plate[0] + 0.08, plate[1], plate[2] + 0.001], [0, 0, 0, 1])
        before = allowed_contacts(w, place, binding, "arm")
        assert ("b1", "table") not in before          # not held yet: nothing is set down
        w.attach("b1", "arm")
        pairs = allowed_contacts(w, place, binding, "arm")
        assert ("b1", "plate") in pairs
        assert ("b1", "table") in pairs
        assert ("b1", "b2") not in pairs and ("b1", "floor") not in pairs
