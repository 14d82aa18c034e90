"""Collision-checker throughput: our ``CollisionChecker.is_valid`` against the raw loop.

The raw loop is the fastest validity check NOTES-deps found (reset the joints with
``resetJointStatesMultiDof``, move the held object to the tip, ``performCollisionDetection``,
read the contacts of the robot and of the held object, any negative distance is a
collision). Both run in the same process, on the same world (so the same Bullet
filters), over the same random configurations, each robot holding an object: the
ratio is the price of our wrapper, and it must stay at or above 0.8.

    python benchmarks/checker.py [--n 3000] [--seed 0] [--out result.json]

``measure()`` is imported by benchmarks/motion.py.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

#: robot -> (problem, joint groups sampled, held object, holding group, room box for a base)
SCENES: dict[str, dict[str, Any]] = {
    "spot": {"problem": "problems/spot_erase_board.yaml", "groups": ["base", "arm"],
             "hold": ("e1", "arm", "Pick"), "base_box": ((-3.5, -0.8), (-0.8, 2.6))},
    "bimanual_iiwa": {"problem": "problems/bimanual_peanut_butter.yaml",
                      "groups": ["left", "right"], "hold": ("k0", "right", "Grasp"),
                      "base_box": None},
    # the usual planning query on the bimanual robot: one arm moves, the other holds still
    "bimanual_iiwa/right": {"problem": "problems/bimanual_peanut_butter.yaml",
                            "groups": ["right"], "hold": ("k0", "right", "Grasp"),
                            "base_box": None},
}


def _configurations(world: Any, joints: list[str], base_box: Any, n: int,
                    rng: np.random.Generator) -> np.ndarray:
    lo, hi = world.joint_limits(joints)
    q = rng.uniform(lo, hi, size=(n, len(joints)))
    if base_box is not None:  # x, y inside a room rather than over the whole URDF range
        (x0, x1), (y0, y1) = base_box
        q[:, 0] = rng.uniform(x0, x1, n)
        q[:, 1] = rng.uniform(y0, y1, n)
    return q


def _hold(world: Any, lp: Any, obj: str, group: str, skill: str) -> None:
    from tasp_cli.world.transforms import compose, invert, pose_from

    grasps = lp.manifest.model.skills[skill].grasps
    g = grasps.poses[0]
    tip_in_obj = pose_from(g.xyz, g.rpy)  # in the object's grasp frame, if it has one
    if grasps.frame is not None and grasps.frame in world.frames(obj):
        tip_in_obj = compose(world.frame_local(obj, grasps.frame), tip_in_obj)
    world.attach(obj, group, invert(tip_in_obj))


def _raw_loop(world: Any, joints: list[str], qs: np.ndarray) -> list[bool]:
    """The NOTES-deps loop, written out plainly."""
    from tasp_cli.world._pb import p

    cid, robot = world.client, world.robot
    idx = [world.rb.joint_index[j] for j in joints]
    (held,) = world.held_bodies()
    group = next(iter(world.attached().values()))
    tip = world.rb.link(world.tip_link(group))
    gp, gq = (v.tolist() for v in world.grasp_of(next(iter(world.attached()))))
    out = []
    for q in qs:
        p.resetJointStatesMultiDof(robot, idx, [[v] for v in q], physicsClientId=cid)
        ls = p.getLinkState(robot, tip, computeForwardKinematics=1, physicsClientId=cid)
        pos, orn = p.multiplyTransforms(ls[4], ls[5], gp, gq)
        p.resetBasePositionAndOrientation(held, pos, orn, physicsClientId=cid)
        p.performCollisionDetection(physicsClientId=cid)
        contacts = p.getContactPoints(bodyA=robot, physicsClientId=cid) + \
            p.getContactPoints(bodyA=held, physicsClientId=cid)
        out.append(all(c[8] >= 0 for c in contacts))
    return out


def _checker_loop(world: Any, joints: list[str], qs: np.ndarray) -> list[bool]:
    valid = world.checker.is_valid
    return [valid(joints, q) for q in qs]


def measure_robot(robot: str, n: int = 3000, seed: int = 0, rounds: int = 3) -> dict[str, Any]:
    from tasp_cli.manifest.load import load_problem
    from tasp_cli.world.scene import World

    scene = SCENES[robot]
    lp = load_problem(ROOT / scene["problem"])
    with World.from_problem(lp) as world:
        joints = [j for g in scene["groups"] for j in world.group_joints(g)]
        _hold(world, lp, *scene["hold"])
        qs = _configurations(world, joints, scene["base_box"], n, np.random.default_rng(seed))
        # ask Python for the numbers as lists of floats, as OMPL's callback would
        qs_list = [list(map(float, q)) for q in qs]
        best = {"raw": 0.0, "checker": 0.0}
        results: dict[str, list[bool]] = {}
        for _ in range(rounds):  # interleaved, best of: the machine is noisy
            for name, loop in (("raw", _raw_loop), ("checker", _checker_loop)):
                t = time.perf_counter()
                results[name] = loop(world, joints, qs_list)  # type: ignore[arg-type]
                best[name] = max(best[name], n / (time.perf_counter() - t))
        agree = float(np.mean(np.array(results["raw"]) == np.array(results["checker"])))
        return {
            "robot": robot, "n": n, "seed": seed, "dof": len(joints),
            "held": scene["hold"][0],
            "checker_checks_per_s": round(best["checker"], 1),
            "raw_checks_per_s": round(best["raw"], 1),
            "checker_to_raw_ratio": round(best["checker"] / best["raw"], 3),
            "valid_fraction": round(float(np.mean(results["checker"])), 3),
            "agreement": round(agree, 4),
        }


def measure(n: int = 3000, seed: int = 0) -> dict[str, Any]:
    """Checks per second of our checker and of the raw loop, per robot, and their ratio."""
    out: dict[str, Any] = {robot: measure_robot(robot, n, seed) for robot in SCENES}
    out["min_checker_to_raw_ratio"] = min(out[r]["checker_to_raw_ratio"] for r in SCENES)
    return out


def _table(result: dict[str, Any]) -> str:
    head = f"{'robot':<20}{'dof':>4}{'checker/s':>12}{'raw/s':>12}{'ratio':>8}{'valid':>8}" \
           f"{'agree':>8}"
    rows = [head, "-" * len(head)]
    for robot in SCENES:
        r = result[robot]
        rows.append(f"{robot:<20}{r['dof']:>4}{r['checker_checks_per_s']:>12.0f}"
                    f"{r['raw_checks_per_s']:>12.0f}{r['checker_to_raw_ratio']:>8.3f}"
                    f"{r['valid_fraction']:>8.3f}{r['agreement']:>8.4f}")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=3000, help="configurations per robot")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, help="write the result as JSON to this file")
    args = ap.parse_args(argv)
    result = measure(args.n, args.seed)
    print(_table(result))
    if args.out:
        args.out.write_text(json.dumps(result, indent=2) + "\n")
    return 0 if result["min_checker_to_raw_ratio"] >= 0.8 else 1


if __name__ == "__main__":
    raise SystemExit(main())
