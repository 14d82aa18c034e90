"""Benchmark execution-time adjustment: `tasp simulate --perturb` over many seeds.

Each scenario is planned once (seed 0) into a temporary bundle; then each seed runs
`tasp simulate BUNDLE --perturb SIGMA --seed N --format json` as its own process (in
parallel, one worker per core), with no rendering. Per scenario: the success rate
(every step succeeded and the goal holds), where the failures happened, and wall
times. Target: at least 90 % at 2 cm for both scenarios. `--out FILE` writes every run
as JSON.

    python benchmarks/simulate.py [--seeds 20] [--sigma 0.02] [--jobs 2] [--out FILE]
    python benchmarks/simulate.py --bundle out/spot --bundle out/bi   # bundles you made
"""

from __future__ import annotations

import argparse
import collections
import concurrent.futures
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {"spot": ROOT / "problems" / "spot_erase_board.yaml",
             "bimanual": ROOT / "problems" / "bimanual_peanut_butter.yaml"}
TARGET = 0.9


def plan(problem: Path, out: Path) -> Path:
    subprocess.run([sys.executable, "-m", "tasp_cli.cli", "plan", str(problem), "-o", str(out),
                    "--seed", "0"], check=True, capture_output=True, timeout=900)
    return out


def run_once(bundle: Path, seed: int, sigma: float) -> dict[str, Any]:
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "tasp_cli.cli", "simulate", str(bundle),
                           "--perturb", str(sigma), "--seed", str(seed), "--format", "json"],
                          capture_output=True, text=True, timeout=900)
    rec: dict[str, Any] = {"seed": seed, "exit": proc.returncode,
                           "wall_s": round(time.perf_counter() - t0, 3)}
    try:
        report = json.loads(proc.stdout)
    except json.JSONDecodeError:
        rec["error"] = proc.stderr.strip().splitlines()[-1:] if proc.stderr else []
        return rec
    rec["message"] = report["message"]
    report = report["data"] or {}
    rec["status"] = report.get("status")
    failed = report.get("failed_step")
    if failed is not None:                  # 1-based, as in the message
        st = report["steps"][failed - 1]
        rec["failed"] = {"step": failed, "skill": st["skill"], "status": st["status"],
                         "reason": st["reason"]}
    rec["replanned"] = sum(len(s["replanned"]) for s in report.get("steps", []))
    return rec


def summarize(name: str, runs: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in runs if r["exit"] == 0]
    where = collections.Counter(f"step {r['failed']['step']} {r['failed']['skill']}"
                                for r in runs if "failed" in r)
    return {"scenario": name, "runs": len(runs), "success": len(ok),
            "success_rate": round(len(ok) / len(runs), 3),
            "meets_target": len(ok) / len(runs) >= TARGET,
            "failures_at": dict(where.most_common()),
            "wall_median_s": round(statistics.median(r["wall_s"] for r in runs), 3)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--sigma", type=float, default=0.02, help="perturbation, m")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--bundle", type=Path, action="append", default=[],
                    help="simulate this bundle (repeatable) instead of planning the shipped "
                    "scenarios")
    ap.add_argument("--out", type=Path, help="write every run as JSON")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="tasp-bench-sim-") as tmp:
        if args.bundle:
            bundles = {b.name: b for b in args.bundle}
        else:
            bundles = {n: plan(p, Path(tmp) / n) for n, p in SCENARIOS.items()}
        results = []
        all_runs: dict[str, list[dict[str, Any]]] = {}
        for name, bundle in bundles.items():
            with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
                runs = list(pool.map(run_once, [bundle] * args.seeds, range(args.seeds),
                                     [args.sigma] * args.seeds))
            all_runs[name] = runs
            results.append(summarize(name, runs))
    print(f"tasp simulate --perturb {args.sigma} over {args.seeds} seeds")
    print(f"{'scenario':<12}{'success':>10}{'rate':>8}{'median s':>10}  failures")
    for r in results:
        fails = "; ".join(f"{k} x{v}" for k, v in r["failures_at"].items()) or "-"
        print(f"{r['scenario']:<12}{r['success']:>6}/{r['runs']:<3}{r['success_rate']:>8.0%}"
              f"{r['wall_median_s']:>10.1f}  {fails}")
    if args.out:
        args.out.write_text(json.dumps({"sigma": args.sigma, "seeds": args.seeds,
                                        "summary": results, "runs": all_runs}, indent=2))
    return 0 if all(r["meets_target"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
