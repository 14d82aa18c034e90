"""Motion-planning benchmark: success and time over seeded queries on the shipped scenes.

Queries (each run with seeds 1..N, default 20, in one process):

- ``iiwa_pillar``: the bimanual robot's right arm swings from ``home`` past a pillar
  added to the shipped bimanual problem (the straight joint-space path hits it).
- ``spot_base_a_to_b``: Spot's base from its start in room A to ``p_d1_b`` in room B
  through the open doorway (grid lattice A*, then shortcut and re-validated);
  ``spot_base_a_to_b_ompl`` is the same query with OMPL in SE2.
- ``spot_arm_erase``: Spot at ``p_b1`` holding the eraser, the arm from ``stow`` to
  the Erase initiation envelope (several IK goals, a region goal).
- ``bimanual_knife``: the left arm from ``home`` to a grasp of the knife while the right
  hand holds the jar (as tests/motion does).

Times are medians per phase: plan (OMPL or A*), simplify (shortcutting), validate
(dense re-check at a tenth of the planning step, and repairs). With ``--out`` the
figures are written as JSON, with the collision checker's throughput against the raw
PyBullet loop (``benchmarks/checker.py``'s ``measure()``) under ``checker_to_raw_ratio``.

    python benchmarks/motion.py [--seeds 20] [--out motion.json] [--no-checker]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import statistics
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

Query = Callable[[Any, int], Any]   # (world, seed) -> MotionResult


def _pillar_problem(tmp: Path) -> Path:
    """The shipped bimanual problem plus a pillar in the right hand's sweep."""
    text = (ROOT / "problems" / "bimanual_peanut_butter.yaml").read_text()
    text = text.replace("manifest: ../manifests/bimanual.yaml",
                        f"manifest: {ROOT / 'manifests' / 'bimanual.yaml'}")
    text = text.replace("\nobjects:\n", "\nobjects:\n  pillar: {shape: {box: [0.12, 0.12, 1.0]},"
                        " pose: {xyz: [0.72, -0.45, 1.25]}}\n", 1)
    path = tmp / "bimanual_pillar.yaml"
    path.write_text(text)
    return path


def _iiwa_pillar(world: Any, seed: int) -> Any:
    from tasp_cli.motion.bind import plan_joints

    right = world.group_joints("right")
    home = np.array([world.named_configuration("home")[j] for j in right])
    goal = home.copy()
    goal[0] -= 1.2
    return plan_joints(world, "right", goal, seed=seed, start=home)


def _spot_base(method: str) -> Query:
    def run(world: Any, seed: int) -> Any:
        from tasp_cli.motion.bind import navigate_base

        goal = world.problem.model.places["p_d1_b"].base
        return navigate_base(world, goal, seed=seed, method=method)
    return run


def _spot_arm_erase(world: Any, seed: int) -> Any:
    from tasp_cli.motion import envelope as env
    from tasp_cli.motion.bind import ik_goals, plan_joints

    m = world.problem.manifest.model
    goal = env.resolve_tip(world, m, m.skills["Erase"].envelope.initiation.tip,
                           {"$board": "b1", "$eraser": "e1", "$at": "p_b1"})
    with world.checker.allowed([("e1", "b1")]):
        goals, _ = ik_goals(world, "arm", goal.pos, goal.quat, seed=seed,
                            tol_xyz=goal.tol_xyz, tol_rpy=goal.tol_rpy, tool=goal.tool)
        return plan_joints(world, "arm", goals, seed=seed)


def _bimanual_knife(world: Any, seed: int) -> Any:
    from tasp_cli.motion import envelope as env
    from tasp_cli.motion.bind import ik_goals, plan_joints

    m = world.problem.manifest.model
    left = world.group_joints("left")
    home = np.array([world.named_configuration("home")[j] for j in left])
    hand = world.hand_links("left")
    allowed = [*(("k0", h) for h in hand), *((h, "table") for h in hand if "finger" in h)]
    with world.checker.allowed(allowed):
        goals = []
        for tg in env.grasp_goals(world, m, m.skills["Grasp"].grasps,
                                  {"$obj": "k0", "$hand": "left"}):
            sols, _ = ik_goals(world, "left", *tg.pose, seed=seed, tol_xyz=tg.tol_xyz,
                               tol_rpy=tg.tol_rpy, count=1, tries=2)
            goals += sols
        return plan_joints(world, "left", goals, seed=seed, start=home)


# ------------------------------------------------------------------- scene setups
@contextmanager
def _world(problem: Path, setup: Callable[[Any], None] | None = None) -> Iterator[Any]:
    from tasp_cli.manifest.load import load_problem
    from tasp_cli.world.scene import World

    with World.from_problem(load_problem(problem)) as w:
        if setup is not None:
            setup(w)
        yield w


def _door_open(w: Any) -> None:
    w.set_model("d1", "open")


def _eraser_at_board(w: Any) -> None:
    from tasp_cli.world.transforms import invert, pose_from

    w.set_positions(w.group_joints("base"), w.problem.model.places["p_b1"].base)
    g = w.problem.manifest.model.skills["Pick"].grasps.poses[0]
    w.attach("e1", "arm", invert(pose_from(g.xyz, g.rpy)))


def _jar_in_right_hand(w: Any) -> None:
    from tasp_cli.motion import envelope as env
    from tasp_cli.world.kinematics import ik

    m = w.problem.manifest.model
    for jt in env.grasp_goals(w, m, m.skills["Grasp"].grasps, {"$obj": "j0", "$hand": "right"}):
        with w.checker.grasping("j0", "right"):
            r = ik(w, "right", *jt.pose, 0.005, 0.05, np.random.default_rng(0))
        if r.ok:
            w.set_positions(w.group_joints("right"), r.q)
            w.attach("j0", "right", jt.grasp)
            return
    raise RuntimeError("no grasp of the jar is reachable")


# ------------------------------------------------------------------- running
def run_query(name: str, problem: Path, setup: Callable[[Any], None] | None, query: Query,
              seeds: int) -> dict[str, Any]:
    rows = []
    with _world(problem, setup) as w:
        for seed in range(1, seeds + 1):
            snap = w.snapshot()
            t = time.perf_counter()
            r = query(w, seed)
            total = time.perf_counter() - t
            w.restore(snap)
            s = r.stats
            rows.append({"seed": seed, "status": str(r.status), "total": total,
                         "plan": s.plan_time, "simplify": s.simplify_time,
                         "validate": s.validate_time, "iterations": s.iterations,
                         "checks": s.plan_checks + s.simplify_checks + s.validate_checks,
                         "raw_length": s.raw_length, "length": s.length,
                         "waypoints": s.waypoints, "repairs": s.repairs})
    ok = [r for r in rows if r["status"] == "solved"]

    def med(key: str, pool: list[dict[str, Any]] = ok) -> float:
        return float(statistics.median(r[key] for r in pool)) if pool else float("nan")

    return {"query": name, "seeds": seeds, "solved": len(ok), "median_total_s": med("total", rows),
            "median_plan_s": med("plan"), "median_simplify_s": med("simplify"),
            "median_validate_s": med("validate"), "median_iterations": med("iterations"),
            "median_checks": med("checks"), "median_raw_length": med("raw_length"),
            "median_length": med("length"), "median_waypoints": med("waypoints"),
            "repairs": sum(r["repairs"] for r in rows), "runs": rows}


def queries(tmp: Path) -> list[tuple[str, Path, Callable[[Any], None] | None, Query]]:
    spot = ROOT / "problems" / "spot_erase_board.yaml"
    bimanual = ROOT / "problems" / "bimanual_peanut_butter.yaml"
    return [
        ("iiwa_pillar", _pillar_problem(tmp), None, _iiwa_pillar),
        ("spot_base_a_to_b", spot, _door_open, _spot_base("lattice")),
        ("spot_arm_erase", spot, _eraser_at_board, _spot_arm_erase),
        ("spot_base_a_to_b_ompl", spot, _door_open, _spot_base("ompl")),
        ("bimanual_knife", bimanual, _jar_in_right_hand, _bimanual_knife),
    ]


def _checker_ratio() -> dict[str, Any]:
    path = ROOT / "benchmarks" / "checker.py"
    if not path.is_file():
        return {"error": "benchmarks/checker.py is missing"}
    spec = importlib.util.spec_from_file_location("tasp_bench_checker", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.measure()


def table(results: list[dict[str, Any]]) -> str:
    head = (f"{'query':<24}{'solved':>8}{'total':>9}{'plan':>9}{'simplify':>10}"
            f"{'validate':>10}{'iters':>8}{'checks':>8}{'length':>15}")
    rows = [head, "-" * len(head)]
    for r in results:
        rows.append(
            f"{r['query']:<24}{r['solved']:>5}/{r['seeds']:<2}{r['median_total_s']:>9.3f}"
            f"{r['median_plan_s']:>9.3f}{r['median_simplify_s']:>10.3f}"
            f"{r['median_validate_s']:>10.3f}{r['median_iterations']:>8.0f}"
            f"{r['median_checks']:>8.0f}"
            f"{r['median_raw_length']:>8.2f}>{r['median_length']:<6.2f}")
    rows.append("times: medians in seconds (plan/simplify/validate over solved runs); "
                "length: raw > simplified")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--only", nargs="*", help="run only these queries")
    ap.add_argument("--out", type=Path, help="write the figures as JSON to this file")
    ap.add_argument("--no-checker", action="store_true", help="skip the checker ratio")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        results = [run_query(name, problem, setup, q, args.seeds)
                   for name, problem, setup, q in queries(Path(tmp))
                   if not args.only or name in args.only]
    print(table(results))
    out: dict[str, Any] = {"queries": {r["query"]: r for r in results}}
    if not args.no_checker:
        checker = _checker_ratio()
        out["checker"] = checker
        out["checker_to_raw_ratio"] = checker.get("min_checker_to_raw_ratio")
        if out["checker_to_raw_ratio"] is not None:
            print(f"collision checker / raw PyBullet loop: {out['checker_to_raw_ratio']:.3f}")
    if args.out:
        args.out.write_text(json.dumps(out, indent=2) + "\n")
    required = ("iiwa_pillar", "spot_base_a_to_b", "spot_arm_erase")
    short = [r["query"] for r in results
             if r["query"] in required and r["solved"] < r["seeds"] * 19 / 20]
    return 1 if short else 0


if __name__ == "__main__":
    raise SystemExit(main())
