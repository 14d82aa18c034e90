"""The planning pipeline on plain callables: a 2-D toy with a wall (no world)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tasp_cli.motion.planner import MotionProblem, PlannerSettings, plan_motion
from tasp_cli.motion.result import MotionError, PlanStatus
from tasp_cli.motion.simplify import first_invalid, shortcut
from tasp_cli.motion.space import JointSpace, bisection_order, concat
from tasp_cli.motion.timing import segment_duration, time_parameterize

SPACE = JointSpace(("x", "y"), np.zeros(2), np.ones(2))
START, GOAL = np.array([0.1, 0.1]), np.array([0.9, 0.1])


def wall(q: np.ndarray) -> bool:
    """A wall at x = 0.5 from the floor up to y = 0.8; the gap is above it."""
    return not (0.45 < q[0] < 0.55 and q[1] < 0.8)


def toy(valid=wall, explain=None) -> MotionProblem:
    return MotionProblem(SPACE, valid, np.array([0.5, 0.25]), explain)


def test_rrtconnect_finds_a_path_around_the_wall() -> None:
    r = plan_motion(toy(), START, GOAL, seed=7)
    assert r.status is PlanStatus.SOLVED and r.solved
    assert np.array_equal(r.path[0], START) and np.array_equal(r.path[-1], GOAL)
    assert max(q[1] for q in r.path) >= 0.8          # it went over the wall
    step = r.stats.length / 1000
    assert first_invalid(SPACE, r.path, wall, step)[0] is None
    assert r.stats.iterations > 0 and r.stats.plan_checks > 0


def test_simplification_shortens_the_raw_path() -> None:
    r = plan_motion(toy(), START, GOAL, seed=7)
    assert r.stats.length < r.stats.raw_length
    assert r.stats.length >= 1.6                      # the wall forces at least ~1.68
    zigzag = np.array([[0.1, 0.1], [0.2, 0.5], [0.3, 0.1], [0.4, 0.5], [0.1, 0.9]])
    out, used = shortcut(SPACE, zigzag, lambda q: True, 0.01, np.random.default_rng(0))
    assert out.tolist() == [[0.1, 0.1], [0.1, 0.9]] and used > 0


def test_dense_revalidation_rejects_a_path_that_clips_a_corner() -> None:
    def post(q: np.ndarray) -> bool:           # a 2 mm post that coarse steps jump over
        return not (abs(q[0] - 0.5005) < 0.001 and abs(q[1] - 0.5005) < 0.001)

    path = np.array([[0.0, 0.0], [1.0, 1.0]])
    assert first_invalid(SPACE, path, post, 0.1)[0] is None
    bad, checks = first_invalid(SPACE, path, post, 0.0005)
    assert bad == 0 and checks > 2


def test_time_parameterization_respects_velocity_limits() -> None:
    r = plan_motion(toy(), START, GOAL, seed=3)
    t, q = r.trajectory.time_from_start, r.trajectory.positions
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    vel = np.abs(np.diff(q, axis=0)) / np.diff(t)[:, None]
    assert np.all(vel <= np.array([0.5, 0.25]) + 1e-9)
    assert np.isclose(vel.max(axis=1) / np.array([0.5, 0.25])[vel.argmax(axis=1)], 1.0).any()
    # the synchronized trapezoid's time covers both limits
    d, v, a = np.array([1.0, 0.2]), np.array([1.0, 1.0]), np.array([0.5, 0.5])
    total = segment_duration(d, v, a)
    u = max(1.0, math.sqrt(2.0))
    assert total == pytest.approx(u + 2.0 / u)
    ta = total - u
    assert np.all(d / (total - ta) <= v + 1e-12)
    assert np.all(d / ((total - ta) * ta) <= a + 1e-12)
    traj = time_parameterize(SPACE, np.array([[0, 0], [0, 0], [1, 0.2]]), v, amax=a)
    assert traj.duration == pytest.approx(total)
    assert np.all(np.diff(traj.time_from_start) > 0)   # the repeated waypoint is dropped


def test_wrapping_yaw_turns_the_short_way_and_unwraps_in_trajectories() -> None:
    se2 = JointSpace(("x", "y", "yaw"), np.array([-1, -1, 0]), np.array([1, 1, 0]), "se2")
    mid = se2.interpolate([0, 0, 3.0], [0, 0, -3.0], 0.5)
    assert abs(abs(mid[2]) - math.pi) < 1e-9
    traj = time_parameterize(se2, np.array([[0, 0, 3.0], [0, 0, -3.0]]), np.ones(3),
                             amax=np.full(3, 1e3))
    assert traj.positions[-1][2] == pytest.approx(2 * math.pi - 3.0)
    assert traj.duration == pytest.approx(segment_duration(np.array([0, 0, 2 * math.pi - 6.0]),
                                                           np.ones(3), np.full(3, 1e3)))
    both = concat([se2, JointSpace(("j",), [-1.0], [1.0])])
    assert both.kind == "se2+vector" and both.names == ("x", "y", "yaw", "j")


def test_bisection_order_covers_every_index_once() -> None:
    order = bisection_order(16).astype(int).tolist()
    assert order[0] == 8 and sorted(order) == list(range(1, 16))


def test_region_goal_ends_at_a_reachable_member() -> None:
    boxed = np.array([0.9, 0.9])                 # enclosed by a ring: unreachable

    def valid(q: np.ndarray) -> bool:
        ring = 0.05 < np.max(np.abs(q - boxed)) < 0.08
        return wall(q) and not ring

    r = plan_motion(toy(valid), START, [boxed, GOAL], seed=2,
                    settings=PlannerSettings(try_direct=False))
    assert r.solved and np.array_equal(r.path[-1], GOAL)


def test_invalid_start_and_goal_carry_the_blame() -> None:
    problem = toy(explain=lambda q: ("wall",) if not wall(q) else ())
    r = plan_motion(problem, [0.5, 0.1], GOAL, seed=1)
    assert r.status is PlanStatus.INVALID_START and r.blame == ("wall",)
    assert r.path.shape == (0, 2) and r.trajectory is None
    r = plan_motion(problem, START, [[0.5, 0.2], [0.52, 0.3]], seed=1)
    assert r.status is PlanStatus.INVALID_GOAL and "wall" in r.message
    r = plan_motion(problem, [1.5, 0.1], GOAL, seed=1)
    assert r.status is PlanStatus.INVALID_START and "'x'" not in r.message and "x" in r.message


def test_a_spent_budget_is_a_status_not_none() -> None:
    def sealed(q: np.ndarray) -> bool:           # the wall reaches the ceiling
        return not 0.45 < q[0] < 0.55

    r = plan_motion(toy(sealed), START, GOAL, seed=1,
                    settings=PlannerSettings(max_iterations=50))
    assert r.status is PlanStatus.BUDGET_EXHAUSTED and r.stats.iterations == 50
    assert "50 iterations" in r.message


@pytest.mark.parametrize(("start", "goal", "settings", "match"), [
    (None, GOAL, None, "no start"),
    (START, None, None, "no goal"),
    (START, np.empty((0, 2)), None, "no configurations"),
    ([0.1, 0.1, 0.1], GOAL, None, "3 values .* 2 joints: x, y"),
    (START, [0.9], None, "goal 0 has 1 values"),
    (START, [0.9, float("nan")], None, "non-finite"),
    (START, GOAL, PlannerSettings(planner="RRTconnect"), "did you mean 'RRTConnect'"),
])
def test_guards_raise_clear_errors(start, goal, settings, match) -> None:
    with pytest.raises(MotionError, match=match):
        plan_motion(toy(), start, goal, seed=1, settings=settings)


def test_backend_refuses_to_solve_without_goals() -> None:
    from tasp_cli.motion import ompl_backend

    with pytest.raises(MotionError, match="without a goal"):
        ompl_backend.solve(SPACE, START, [], wall, step=0.01, seed=1)


def test_an_exception_in_the_validity_callable_propagates() -> None:
    def broken(q: np.ndarray) -> bool:
        if q[1] > 0.5:
            raise RuntimeError("checker died")
        return wall(q)

    with pytest.raises(RuntimeError, match="checker died"):
        plan_motion(toy(broken), START, GOAL, seed=1)


@pytest.mark.parametrize("planner", ["RRTConnect", "RRT", "LBKPIECE1"])
def test_planners_are_selectable_and_reproducible(planner: str) -> None:
    cfg = PlannerSettings(planner=planner, try_direct=False, max_iterations=5000)
    a = plan_motion(toy(), START, GOAL, seed=11, settings=cfg)
    plan_motion(toy(), START, [0.9, 0.9], seed=5, settings=cfg)   # something in between
    b = plan_motion(toy(), START, GOAL, seed=11, settings=cfg)
    assert a.solved and a.stats.planner == planner
    assert a.path.tobytes() == b.path.tobytes()


def test_importing_the_motion_layer_loads_neither_ompl_nor_pybullet() -> None:
    import subprocess
    import sys

    code = ("import sys, tasp_cli.motion as m\n"
            "from tasp_cli.motion import planner, navigate, bind, occupancy, mapfile\n"
            "m.PlanStatus, m.JointSpace\n"
            "print(sorted(k for k in sys.modules if k.split('.')[0] in "
            "('ompl', 'pybullet', 'scipy')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=60)
    assert out.stdout.strip() == "[]"
