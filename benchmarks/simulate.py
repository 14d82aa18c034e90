"""Benchmark execution-time adjustment: `tasp simulate --perturb` over many seeds.

Each scenario is planned once (`--seed 0`) into a temporary bundle; then each seed runs
`tasp simulate BUNDLE --perturb SIGMA --seed N --format json` as its own process (one
worker per job), with no rendering. Per scenario and perturbation: the success rate
(every step succeeded and the goal holds), the failing step classes (step status and
skill, with the reasons), and the wall and CPU (user+sys) time per run, against the
targets in TARGETS.

    python benchmarks/simulate.py [--seeds 20] [--jobs 2] [--out FILE]
    python benchmarks/simulate.py --scenario spot --sigma 0.03 --seeds 10
    python benchmarks/simulate.py --bundle out/spot --sigma 0.02   # a bundle you made
    python benchmarks/simulate.py --smoke            # CI: 2 seeds of each scenario

Exit status: 0 every measured (scenario, sigma) with a target meets it (always 0 with
`--smoke`, whose figures are reported, never asserted), 1 otherwise.
"""

from __future__ import annotations

import argparse
import collections
import concurrent.futures
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"
SCENARIOS = {"spot": PROBLEMS / "spot_erase_board.yaml",
             "bimanual": PROBLEMS / "bimanual_peanut_butter.yaml",
             "kuka_cook": PROBLEMS / "bench" / "kuka_cook.yaml",
             "packed_blocks": PROBLEMS / "bench" / "packed_blocks.yaml",
             # our own scenario of the bimanual Spread's class (a tool seen hanging,
             # then laid flat on its surface), on another robot
             "iiwa_paint": PROBLEMS / "bench" / "iiwa_paint.yaml",
             # our own scenario of the bimanual Open's class (a playback whose nominal
             # waypoints fold an elbow to its limit), on another robot
             "iiwa_pump": PROBLEMS / "bench" / "iiwa_pump.yaml"}
#: Success-rate targets per scenario and perturbation sigma (m) (issue 16).
TARGETS: dict[str, dict[float, float]] = {
    "spot": {0.02: 0.95, 0.03: 0.90},
    "bimanual": {0.02: 0.95, 0.03: 0.90},
    "kuka_cook": {0.02: 0.95, 0.03: 0.90},
    "packed_blocks": {0.01: 0.90},
    "iiwa_paint": {0.02: 0.95, 0.03: 0.90},
    "iiwa_pump": {0.02: 0.95, 0.03: 0.90},
}
DEFAULT_TARGET = 0.9


def plan(problem: Path, out: Path) -> Path:
    subprocess.run([sys.executable, "-m", "tasp_cli.cli", "plan", str(problem), "-o", str(out),
                    "--seed", "0"], check=True, capture_output=True, timeout=900)
    return out


def run_once(bundle: Path, seed: int, sigma: float) -> dict[str, Any]:
    """One simulated run as its own process; the report's outcome and where it failed."""
    t0 = time.perf_counter()
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run([sys.executable, "-m", "tasp_cli.cli", "simulate", str(bundle),
                           "--perturb", str(sigma), "--seed", str(seed), "--format", "json"],
                          capture_output=True, text=True, timeout=900)
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)   # this worker runs one child at a time
    cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    rec: dict[str, Any] = {"seed": seed, "exit": proc.returncode,
                           "wall_s": round(time.perf_counter() - t0, 3), "cpu_s": round(cpu, 3)}
    try:
        report = json.loads(proc.stdout)
    except json.JSONDecodeError:
        rec["error"] = proc.stderr.strip().splitlines()[-1:] if proc.stderr else []
        rec["class"] = "crash"
        return rec
    rec["message"] = report["message"]
    report = report["data"] or {}
    rec["status"] = report.get("status")
    failed = report.get("failed_step")
    if failed is not None:                  # 1-based, as in the message
        st = report["steps"][failed - 1]
        rec["failed"] = {"step": failed, "skill": st["skill"], "status": st["status"],
                         "reason": st["reason"]}
        rec["class"] = f"{st['skill'].split('(')[0]} {st['status']}"
    elif report.get("status") not in (None, "success"):
        rec["class"] = report["status"]
    rec["replanned"] = sum(len(s["replanned"]) for s in report.get("steps", []))
    return rec


def summarize(name: str, sigma: float, runs: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in runs if r["exit"] == 0]
    classes = collections.Counter(r["class"] for r in runs if "class" in r)
    where = collections.Counter(f"step {r['failed']['step']} {r['failed']['skill']}"
                                for r in runs if "failed" in r)
    walls = [r["wall_s"] for r in runs]
    cpus = [r["cpu_s"] for r in runs]
    target = TARGETS.get(name, {}).get(sigma)
    rate = len(ok) / len(runs)
    return {"scenario": name, "sigma": sigma, "runs": len(runs), "success": len(ok),
            "success_rate": round(rate, 3), "target": target,
            "meets_target": None if target is None else rate >= target,
            "failure_classes": dict(classes.most_common()),
            "failures_at": dict(where.most_common()),
            "failed_seeds": {r["seed"]: r.get("message", r.get("error")) for r in runs
                             if r["exit"] != 0},
            "wall_median_s": round(statistics.median(walls), 3),
            "wall_min_s": round(min(walls), 3), "wall_max_s": round(max(walls), 3),
            "cpu_median_s": round(statistics.median(cpus), 3),
            "cpu_min_s": round(min(cpus), 3), "cpu_max_s": round(max(cpus), 3)}


def print_table(results: list[dict[str, Any]], seeds: list[int]) -> None:
    print(f"tasp simulate --perturb SIGMA over seeds {seeds[0]}..{seeds[-1]}")
    print(f"{'scenario':<15}{'sigma':>6}{'success':>10}{'rate':>7}{'target':>8}"
          f"{'median s':>10}{'cpu s':>8}  failures")
    for r in results:
        fails = "; ".join(f"{k} x{v}" for k, v in r["failure_classes"].items()) or "-"
        tgt = "-" if r["target"] is None else f"{r['target']:.0%}"
        print(f"{r['scenario']:<15}{r['sigma']:>6.3f}{r['success']:>6}/{r['runs']:<3}"
              f"{r['success_rate']:>7.0%}{tgt:>8}{r['wall_median_s']:>10.1f}"
              f"{r['cpu_median_s']:>8.1f}  {fails}")


def write(out: Path, seeds: list[int], results: list[dict[str, Any]],
          runs: dict[str, list[dict[str, Any]]]) -> None:
    out.write_text(json.dumps({"seeds": seeds, "summary": results, "runs": runs}, indent=2))


def parse_args() -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20, help="seeds 1..N (default 20)")
    ap.add_argument("--sigma", type=float, action="append", default=[],
                    help="perturbation, m (repeatable; default: each scenario's targets)")
    ap.add_argument("--scenario", action="append", choices=sorted(SCENARIOS), default=[],
                    help="a shipped scenario (repeatable; default all)")
    ap.add_argument("--jobs", type=int, default=1, help="parallel runs (default 1)")
    ap.add_argument("--bundle", type=Path, action="append", default=[],
                    help="simulate this bundle (repeatable) instead of planning the shipped "
                    "scenarios; needs --sigma")
    ap.add_argument("--smoke", action="store_true",
                    help="2 seeds, the first sigma of each scenario; never fails on figures")
    ap.add_argument("--out", type=Path, help="write the summary and every run as JSON")
    return ap.parse_args()


def main() -> int:
    args = parse_args()
    if args.bundle and not args.sigma:
        print("--bundle needs --sigma", file=sys.stderr)
        return 2
    seeds = list(range(1, (2 if args.smoke else args.seeds) + 1))
    names = args.scenario or list(SCENARIOS)
    results: list[dict[str, Any]] = []
    all_runs: dict[str, list[dict[str, Any]]] = {}
    with tempfile.TemporaryDirectory(prefix="tasp-bench-sim-") as tmp:
        if args.bundle:
            bundles = {b.name: b for b in args.bundle}
        else:
            bundles = {n: plan(SCENARIOS[n], Path(tmp) / n) for n in names}
        for name, bundle in bundles.items():
            sigmas = args.sigma or sorted(TARGETS.get(name, {0.02: DEFAULT_TARGET}))
            if args.smoke:
                sigmas = sigmas[:1]
            for sigma in sigmas:
                with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
                    runs = list(pool.map(run_once, [bundle] * len(seeds), seeds,
                                         [sigma] * len(seeds)))
                all_runs[f"{name}@{sigma}"] = runs
                results.append(summarize(name, sigma, runs))
                if args.out:   # after each (scenario, sigma): a long sweep cut short keeps
                    write(args.out, seeds, results, all_runs)   # what it measured
    print_table(results, seeds)
    if args.smoke:
        return 0
    return 0 if all(r["meets_target"] is not False for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
