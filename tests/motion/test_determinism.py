"""Same seed, same path: in one process after other queries, in a second world, and in
a fresh process with a different PYTHONHASHSEED."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import textwrap

import numpy as np

from tasp_cli.motion.planner import MotionProblem, PlannerSettings, plan_motion
from tasp_cli.motion.seeding import derive_seed
from tasp_cli.motion.space import JointSpace

TOY = textwrap.dedent("""
    import hashlib, numpy as np
    from tasp_cli.motion.planner import MotionProblem, PlannerSettings, plan_motion
    from tasp_cli.motion.space import JointSpace
    space = JointSpace(("x", "y"), np.zeros(2), np.ones(2))
    wall = lambda q: not (0.45 < q[0] < 0.55 and q[1] < 0.8)
    problem = MotionProblem(space, wall, np.array([0.5, 0.5]))
    cfg = PlannerSettings(try_direct=False)
    r = plan_motion(problem, [0.1, 0.1], [0.9, 0.1], seed=42, settings=cfg)
    print(hashlib.sha256(r.path.tobytes() + r.trajectory.time_from_start.tobytes())
          .hexdigest())
""")


def _digest(r) -> str:
    return hashlib.sha256(r.path.tobytes() + r.trajectory.time_from_start.tobytes()).hexdigest()


def _toy(seed: int, goal=(0.9, 0.1)):
    space = JointSpace(("x", "y"), np.zeros(2), np.ones(2))
    problem = MotionProblem(space, lambda q: not (0.45 < q[0] < 0.55 and q[1] < 0.8),
                            np.array([0.5, 0.5]))
    return plan_motion(problem, [0.1, 0.1], goal, seed=seed,
                       settings=PlannerSettings(try_direct=False))


def test_same_seed_same_path_whatever_ran_before() -> None:
    first = _digest(_toy(42))
    _toy(7, goal=(0.9, 0.9))                  # other OMPL objects, other seeds
    _toy(8)
    assert _digest(_toy(42)) == first
    assert _digest(_toy(43)) != first


def test_same_path_in_a_fresh_process_with_another_hash_seed() -> None:
    here = _digest(_toy(42))
    outs = []
    for hashseed in ("0", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": hashseed}
        out = subprocess.run([sys.executable, "-c", TOY], env=env, capture_output=True,
                             text=True, timeout=120, check=True)
        outs.append(out.stdout.strip())
        assert "nanobind" not in out.stderr and "Random number" not in out.stderr
    assert outs == [here, here]


def test_derived_seeds_are_stable_and_valid_for_ompl() -> None:
    assert derive_seed(0, "plan") == derive_seed(0, "plan")
    assert derive_seed(0, "plan") != derive_seed(1, "plan")
    seeds = [derive_seed(s, "x") for s in range(200)]
    assert all(1 <= s < 2**31 for s in seeds)


WORLD = textwrap.dedent("""
    import hashlib, sys, numpy as np
    from tasp_cli.manifest.load import load_problem
    from tasp_cli.motion.bind import plan_joints
    from tasp_cli.motion.planner import PlannerSettings
    from tasp_cli.world.scene import World
    with World.from_problem(load_problem(sys.argv[1])) as w:
        goal = [-1.0, 0.0, 1.5707963, 0.0, -1.14, 2.25, 0.0, -1.11, 0.0]
        r = plan_joints(w, ["base", "arm"], goal, seed=9,
                        settings=PlannerSettings(try_direct=False))
        print(hashlib.sha256(r.path.tobytes()).hexdigest())
""")
WHOLE_BODY_GOAL = [-1.0, 0.0, 1.5707963, 0.0, -1.14, 2.25, 0.0, -1.11, 0.0]


def _whole_body(world) -> str:
    from tasp_cli.motion.bind import plan_joints

    r = plan_joints(world, ["base", "arm"], WHOLE_BODY_GOAL, seed=9,
                    settings=PlannerSettings(try_direct=False))
    assert r.solved and r.stats.iterations > 0          # OMPL ran, not a straight line
    return hashlib.sha256(r.path.tobytes()).hexdigest()


def test_a_second_world_does_not_change_results(spot_lp) -> None:
    from tasp_cli.world.scene import World

    with World.from_problem(spot_lp) as a:
        first = _whole_body(a)
        with World.from_problem(spot_lp) as b:
            _toy(3)
            assert _whole_body(b) == first
            b.set_model("d1", "open")                   # b changes; a must not care
        assert _whole_body(a) == first


def test_world_query_is_identical_in_a_fresh_process(spot_lp) -> None:
    from tasp_cli.world.scene import World

    with World.from_problem(spot_lp) as w:
        here = _whole_body(w)
    env = {**os.environ, "PYTHONHASHSEED": "987"}
    out = subprocess.run([sys.executable, "-c", WORLD, str(spot_lp.path)], env=env,
                         capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.strip() == here
    assert "nanobind" not in out.stderr and "Random number" not in out.stderr
