"""Grid navigation on plain callables: rasterization, footprint lattice, blame, ROS maps.

The layout is the Spot problem's, drawn directly as boxes: two rooms, a 0.9 m doorway
at x = 0 closed by the door d1, and a 1.2 x 0.6 m (padded) footprint."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tasp_cli.motion.grid import (
    OccupancyGrid,
    box_polygon,
    convex_hull,
    footprint_kernels,
    squares_hit,
)
from tasp_cli.motion.lattice import components, cspace_obstacles
from tasp_cli.motion.mapfile import MapFileError, read_ros_map
from tasp_cli.motion.navigate import navigate, on_grid
from tasp_cli.motion.result import PlanStatus
from tasp_cli.motion.simplify import first_invalid
from tasp_cli.motion.space import JointSpace

WALLS = {
    "wall_north": (0.0, 3.05, 8.2, 0.1), "wall_south": (0.0, -1.45, 8.2, 0.1),
    "wall_west": (-4.05, 0.8, 0.1, 4.6), "wall_east": (4.05, 0.8, 0.1, 4.6),
    "wall_mid_south": (0.0, -0.975, 0.1, 1.05), "wall_mid_north": (0.0, 1.75, 0.1, 2.6),
}
DOOR = {"closed": (0.0, 0.0, 0.04, 0.9), "open": (0.45, -0.45, 0.9, 0.04)}
FOOTPRINT = box_polygon(1.1, 0.5, 0.05)
SE2 = JointSpace(("x", "y", "yaw"), np.array([-4.2, -1.6, 0]), np.array([4.2, 3.2, 0]), "se2")
ROOM_A, ROOM_B = np.array([-1.5, 2.0, 0.0]), np.array([1.45, 0.25, math.pi])


def rect(cx: float, cy: float, sx: float, sy: float) -> np.ndarray:
    return np.array([[cx - sx / 2, cy - sy / 2], [cx + sx / 2, cy - sy / 2],
                     [cx + sx / 2, cy + sy / 2], [cx - sx / 2, cy + sy / 2]])


def overlap(p1: np.ndarray, p2: np.ndarray) -> bool:
    for poly in (p1, p2):
        for k in range(len(poly)):
            e = poly[(k + 1) % len(poly)] - poly[k]
            n = np.array([-e[1], e[0]])
            a, b = p1 @ n, p2 @ n
            if a.max() <= b.min() or b.max() <= a.min():
                return False
    return True


def scene(door: str):
    boxes = {**WALLS, "d1": DOOR[door]}
    grid = OccupancyGrid.covering([-4.2, -1.6], [4.2, 3.2], 0.05)
    polys = {n: rect(*b) for n, b in boxes.items()}
    for n, p in polys.items():
        grid.add_polygon(n, p)

    def valid(q: np.ndarray) -> bool:       # the exact footprint against the exact boxes
        c, s = math.cos(q[2]), math.sin(q[2])
        fp = FOOTPRINT @ np.array([[c, -s], [s, c]]).T + q[:2]
        return not any(overlap(fp, p) for p in polys.values())

    return grid, valid


@pytest.fixture(scope="module")
def kernels():
    return footprint_kernels(FOOTPRINT, 0.05, 16)


def test_rasterization_marks_exactly_the_overlapped_cells() -> None:
    grid = OccupancyGrid.covering([0, 0], [1, 1], 0.1)
    grid.add_polygon("box", rect(0.5, 0.5, 0.2, 0.2))          # edges on cell boundaries
    assert grid.layers["box"].sum() == 4
    grid.add_polygon("tilted", convex_hull([[0.05, 0.05], [0.25, 0.05], [0.05, 0.25]]))
    assert grid.layers["tilted"][0, 0] and grid.layers["tilted"][1, 1]
    assert not grid.layers["tilted"][2, 2]
    assert grid.owners(np.array([[4, 4], [9, 9]])) == ["box"]
    hit = squares_hit(rect(0, 0, 1, 1), np.array([0.6, 0.4]), np.array([0.0, 0.0]), 0.1)
    assert hit.tolist() == [False, True]


def test_footprint_kernels_and_cspace_agree_with_brute_force(kernels) -> None:
    # 1.2 x 0.6 m centred on a cell centre: 12.5 cells either way overlapped -> 25 x 13
    assert kernels.kernels[0].sum() == 25 * 13
    assert kernels.kernels[4].sum() == 13 * 25          # a quarter turn
    rng = np.random.default_rng(0)
    occ = rng.random((40, 30)) < 0.01
    c = cspace_obstacles(occ, kernels)
    r = kernels.radius
    pad = np.pad(occ, r, constant_values=True)
    for h in (0, 3, 9):
        k = kernels.kernels[h]
        want = np.array([[(pad[i:i + 2 * r + 1, j:j + 2 * r + 1] & k).any()
                          for j in range(30)] for i in range(40)])
        assert np.array_equal(c[h], want)


def test_components_wrap_around_the_heading_axis() -> None:
    free = np.zeros((4, 3, 3), dtype=bool)
    free[0, 0, 0] = free[3, 0, 0] = True       # first and last heading: neighbours
    free[1, 2, 2] = True
    lab = components(free)
    assert lab[0, 0, 0] == lab[3, 0, 0] != lab[1, 2, 2]


def test_open_door_gives_a_path_through_the_doorway(kernels) -> None:
    grid, valid = scene("open")
    r = navigate(grid, kernels, SE2, ROOM_A, ROOM_B, is_valid=valid, velocity=np.ones(3),
                 seed=1, candidates={"d1"})
    assert r.status is PlanStatus.SOLVED
    assert np.array_equal(r.path[0], ROOM_A) and SE2.distance(r.path[-1], ROOM_B) < 1e-9
    crossing = [SE2.interpolate(a, b, t) for a, b in zip(r.path[:-1], r.path[1:], strict=True)
                for t in np.linspace(0, 1, 200)]
    at_wall = [q for q in crossing if abs(q[0]) < 0.06]
    assert at_wall and all(-0.45 < q[1] < 0.45 for q in at_wall)   # through the doorway
    assert first_invalid(SE2, r.path, valid, 0.002)[0] is None      # 10x the final step
    t = r.trajectory.time_from_start
    assert np.all(np.diff(t) >= 0)
    assert np.all(np.abs(np.diff(r.trajectory.positions, axis=0))
                  <= np.diff(t)[:, None] * 1.0 + 1e-9)


def test_closed_door_is_a_fast_definite_no_path_that_blames_it(kernels) -> None:
    grid, valid = scene("closed")
    r = navigate(grid, kernels, SE2, ROOM_A, ROOM_B, is_valid=valid, velocity=np.ones(3),
                 seed=1, candidates={"d1"})
    assert r.status is PlanStatus.NO_PATH and r.blame == ("d1",)
    assert "d1" in r.bounding and "wall_mid_north" in r.bounding
    assert len(r.cells) > 0 and np.all(np.abs(r.cells[:, 0]) < 1.0)   # at the doorway
    assert np.all(np.abs(r.cells[:, 1]) < 1.2)
    # decided by connectivity after one short optimistic search, not by exhausting A*
    from tasp_cli.motion.navigate import NavSettings

    assert r.stats.iterations <= NavSettings().optimistic_expansions
    unblamed = navigate(grid, kernels, SE2, ROOM_A, ROOM_B, is_valid=valid,
                        velocity=np.ones(3), seed=1, candidates=set())
    assert unblamed.status is PlanStatus.NO_PATH and unblamed.blame == ()
    assert "fixed geometry" in unblamed.message


def test_start_and_goal_in_collision_are_reported(kernels) -> None:
    grid, valid = scene("open")
    r = navigate(grid, kernels, SE2, [0.0, 1.0, 0.0], ROOM_B, is_valid=valid,
                 velocity=np.ones(3), seed=1, explain=lambda q: ["wall_mid_north"])
    assert r.status is PlanStatus.INVALID_START and r.blame == ("wall_mid_north",)
    r = navigate(grid, kernels, SE2, ROOM_A, [4.0, 0.0, 0.0], is_valid=valid,
                 velocity=np.ones(3), seed=1)
    assert r.status is PlanStatus.INVALID_GOAL


def test_ros_map_is_read_and_navigated(tmp_path, kernels) -> None:
    from PIL import Image

    w, h = 120, 60                       # a 6 x 3 m map, two rooms
    img = np.full((h, w), 254, dtype=np.uint8)      # free (white)
    img[[0, -1], :] = img[:, [0, -1]] = 0           # outer walls (black)
    img[:, 59:61] = 0                               # the dividing wall...
    img[22:40, 59:61] = 254                         # ...with a 0.9 m doorway
    img[5:10, 5:10] = 128                           # an unknown (grey) patch
    Image.fromarray(img).save(tmp_path / "map.pgm")
    (tmp_path / "map.yaml").write_text(
        "image: map.pgm\nresolution: 0.05\norigin: [-3.0, -1.5, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    grid = read_ros_map(tmp_path / "map.yaml")
    assert grid.shape == (120, 60) and grid.origin == (-3.0, -1.5)
    assert grid.layers["map"][60, 5] and not grid.layers["map"][60, 30]   # wall, doorway
    i, j = grid.cell_of(-2.65, 1.1)                # image rows 5..9: near the top (y max)
    assert grid.layers["unknown"][i, j] and not grid.layers["map"][i, j]
    occ = grid.occupied

    def valid(q: np.ndarray) -> bool:               # the footprint's cells on the map
        c, s = math.cos(q[2]), math.sin(q[2])
        fp = FOOTPRINT @ np.array([[c, -s], [s, c]]).T + q[:2]
        probe = OccupancyGrid(grid.origin, grid.resolution, grid.shape)
        probe.add_polygon("fp", fp)
        return not (probe.layers["fp"] & occ).any()

    space = JointSpace(("x", "y", "yaw"), [-3, -1.5, 0], [3, 1.5, 0], "se2")
    r = navigate(grid, kernels, space, [-1.5, 0.0, 0.0], [1.5, 0.0, 0.0], is_valid=valid,
                 velocity=np.ones(3), seed=2)
    assert r.solved
    closed = read_ros_map(tmp_path / "map.yaml")
    closed.layers["map"][59:61, :] = True
    r = navigate(closed, kernels, space, [-1.5, 0.0, 0.0], [1.5, 0.0, 0.0], is_valid=valid,
                 velocity=np.ones(3), seed=2)
    assert r.status is PlanStatus.NO_PATH and "map" in r.bounding


def test_bad_map_files_say_what_is_wrong(tmp_path) -> None:
    (tmp_path / "m.yaml").write_text("image: nope.png\nresolution: 0.05\n")
    with pytest.raises(MapFileError, match="missing origin"):
        read_ros_map(tmp_path / "m.yaml")
    (tmp_path / "m.yaml").write_text("image: nope.png\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(MapFileError, match="cannot read the image"):
        read_ros_map(tmp_path / "m.yaml")


def test_a_pose_free_on_the_grid_is_free_at_cell_centres_and_headings(kernels) -> None:
    # on_grid is what shortcutting takes as free without the exact check: at the poses
    # the lattice is made of it must never call a colliding pose free
    grid, valid = scene("open")
    free = ~cspace_obstacles(grid.occupied, kernels)
    fast = on_grid(grid, kernels, free)
    rng = np.random.default_rng(3)
    said_free = 0
    for _ in range(400):
        h, i, j = (int(rng.integers(n)) for n in free.shape)
        x, y = grid.center(i, j)
        q = np.array([float(x), float(y), float(kernels.yaw(h))])
        if fast(q):
            said_free += 1
            assert valid(q), q
    assert said_free > 50
    assert not fast(np.array([10.0, 0.0, 0.0]))           # outside the grid


def test_grid_checked_shortcuts_count_every_exact_check(kernels) -> None:
    # the exact check runs only where the grid is not sure, and the path it passes is
    # valid at ten times the final resolution
    grid, valid = scene("open")
    calls = []

    def counted(q: np.ndarray) -> bool:
        calls.append(1)
        return valid(q)

    r = navigate(grid, kernels, SE2, ROOM_A, ROOM_B, is_valid=counted, velocity=np.ones(3),
                 seed=2, candidates={"d1"})
    assert r.status is PlanStatus.SOLVED
    assert first_invalid(SE2, r.path, valid, 0.002)[0] is None
    assert r.stats.validate_checks > 0
    # shortcutting asked the exact check less than the one final pass did (exactly
    # everywhere, it asks it about 4000 times here)
    assert len(calls) - r.stats.validate_checks < r.stats.validate_checks
