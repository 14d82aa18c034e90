"""Benchmark `tasp plan` end to end on the shipped scenarios.

Each run is a whole process (`python -m tasp_cli.cli plan ... --format json`), so the
wall time includes start-up, as a user sees it. Per run: success, wall time, time per
phase (from the plan's statistics), task plans tried, facts learned. Prints a table;
`--out FILE` writes every figure as JSON. No storyboard is rendered (rendering stays
out of timed runs).

    python benchmarks/plan.py [--seeds 10] [--out bench-plan.json]
"""

from __future__ import annotations

import argparse
import json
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
TARGET_S = {"spot": 3.0, "bimanual": 2.0}


def run_once(problem: Path, seed: int, out: Path) -> dict[str, Any]:
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "tasp_cli.cli", "plan", str(problem),
                           "-o", str(out), "--seed", str(seed), "--format", "json"],
                          capture_output=True, text=True, timeout=600)
    wall = time.perf_counter() - t0
    rec: dict[str, Any] = {"seed": seed, "exit": proc.returncode, "wall_s": round(wall, 3)}
    if proc.returncode == 0:
        summary = json.loads(proc.stdout)["data"]
        st = summary["statistics"]
        rec.update(steps=summary["length"], task_plans=st["task_plans"], facts=st["facts"],
                   phases_s=st["phases_s"], in_process_s=st["wall_s"],
                   startup_s=round(wall - st["wall_s"], 3))
    else:
        rec["error"] = proc.stderr.strip().splitlines()[-1:] if proc.stderr else []
    return rec


def summarize(name: str, runs: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in runs if r["exit"] == 0]
    walls = sorted(r["wall_s"] for r in runs)
    phases: dict[str, float] = {}
    for key in sorted({k for r in ok for k in r["phases_s"]}):
        phases[key] = round(statistics.median(r["phases_s"].get(key, 0.0) for r in ok), 3)
    med = statistics.median(walls)
    return {
        "scenario": name, "runs": len(runs), "success": len(ok),
        "success_rate": len(ok) / len(runs),
        "wall_median_s": round(med, 3), "wall_min_s": walls[0], "wall_max_s": walls[-1],
        "startup_median_s": round(statistics.median(r["startup_s"] for r in ok), 3) if ok
        else None,
        "phases_median_s": phases,
        "task_plans_median": statistics.median(r["task_plans"] for r in ok) if ok else None,
        "facts_median": statistics.median(r["facts"] for r in ok) if ok else None,
        "steps_median": statistics.median(r["steps"] for r in ok) if ok else None,
        "target_wall_s": TARGET_S[name], "meets_target": med <= TARGET_S[name]
        and len(ok) == len(runs),
        "per_run": runs,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--only", choices=sorted(SCENARIOS))
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, problem in SCENARIOS.items():
            if args.only and name != args.only:
                continue
            runs = [run_once(problem, s, Path(tmp) / f"{name}-{s}") for s in range(args.seeds)]
            results.append(summarize(name, runs))
    print(f"{'scenario':<10} {'ok':>6} {'median s':>9} {'min-max s':>13} {'start-up':>9} "
          f"{'plans':>6} {'facts':>6}  phases (median s)")
    for r in results:
        phases = ", ".join(f"{k} {v:.2f}" for k, v in r["phases_median_s"].items())
        print(f"{r['scenario']:<10} {r['success']:>3}/{r['runs']:<2} {r['wall_median_s']:>9.2f} "
              f"{r['wall_min_s']:>6.2f}-{r['wall_max_s']:<6.2f} "
              f"{r['startup_median_s'] or 0:>9.2f} {r['task_plans_median'] or 0:>6} "
              f"{r['facts_median'] or 0:>6}  {phases}")
        print(f"{'':<10} target {r['target_wall_s']} s: "
              f"{'met' if r['meets_target'] else 'MISSED'}")
    if args.out:
        args.out.write_text(json.dumps({"benchmark": "plan", "results": results}, indent=1))


if __name__ == "__main__":
    main()
