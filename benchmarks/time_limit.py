"""How far past `--time-limit` does a whole `tasp plan` process run? Target: <= 0.3 s.

Each run is a whole process (`python -m tasp_cli.cli plan PROBLEM --time-limit L`),
timed from the parent around fork and exit, so start-up, imports, world building and
the exit are all inside the figure. Instances are the scaled families' largest
members (generated into a temporary folder by `benchmarks/gen/<family>.py`), which take
longer than the limits on this machine, so each run meets its limit. Per (instance,
limit): exit codes, median and maximum wall time, overshoot (wall - limit); also
whether any process of the run's group (Fast Downward's translator or search) outlived
it. The target applies to limits of 1 s and more.

    python benchmarks/time_limit.py [--smoke] [--repeats 5] [--out FILE]

`--smoke` (CI): one instance, limit 1 s, two runs. Exit 0 when the harness ran; the
figures are reported, not asserted (a loaded CI machine is not this one).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 0.3
FULL = {"instances": [("rooms", 8), ("clutter", 6), ("packed", 8)], "limits": [1.0, 2.0, 3.0]}
SMOKE = {"instances": [("rooms", 8)], "limits": [1.0]}


def generate(family: str, size: int, folder: Path) -> Path:
    path = ROOT / "benchmarks" / "gen" / f"{family}.py"
    spec = importlib.util.spec_from_file_location(f"tasp_bench_gen_{family}", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return Path(mod.write(size, folder))


def run_once(problem: Path, limit: float, out: Path) -> dict[str, Any]:
    cmd = [sys.executable, "-m", "tasp_cli.cli", "plan", str(problem), "-o", str(out),
           "--time-limit", f"{limit:g}"]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, start_new_session=True)
    _, err = proc.communicate(timeout=limit + 120)
    wall = time.perf_counter() - t0
    time.sleep(0.05)
    survivors = True
    try:
        os.killpg(proc.pid, 0)
    except ProcessLookupError:
        survivors = False
    if survivors:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    last = err.decode(errors="replace").strip().splitlines()[-1:] or [""]
    return {"exit": proc.returncode, "wall_s": round(wall, 3),
            "overshoot_s": round(wall - limit, 3), "orphans": survivors, "last_line": last[0]}


def measure(cfg: dict[str, Any], repeats: int) -> dict[str, Any]:
    rows = []
    with tempfile.TemporaryDirectory(prefix="tasp-bench-limit-") as tmp:
        for family, size in cfg["instances"]:
            problem = generate(family, size, Path(tmp))
            for limit in cfg["limits"]:
                runs = [run_once(problem, limit, Path(tmp) / f"out-{family}-{i}")
                        for i in range(repeats)]
                over = [r["overshoot_s"] for r in runs]
                row = {"instance": f"{family}_{size}", "limit_s": limit,
                       "exits": sorted({r["exit"] for r in runs}),
                       "wall_median_s": round(statistics.median(r["wall_s"] for r in runs), 3),
                       "overshoot_median_s": round(statistics.median(over), 3),
                       "overshoot_min_s": min(over), "overshoot_max_s": max(over),
                       "orphans": sum(r["orphans"] for r in runs), "runs": runs}
                rows.append(row)
                print(f"{row['instance']:>10}  limit {limit:g} s: wall median "
                      f"{row['wall_median_s']:.2f} s, overshoot median "
                      f"{row['overshoot_median_s']:+.2f} s (min {min(over):+.2f}, max "
                      f"{max(over):+.2f}), exits {row['exits']}, orphans {row['orphans']}",
                      flush=True)
    worst = max(r["overshoot_max_s"] for r in rows)
    return {"target_s": TARGET_S, "repeats": repeats, "rows": rows,
            "worst_overshoot_s": worst, "met": worst <= TARGET_S,
            "orphans": sum(r["orphans"] for r in rows)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="one instance, 1 s, two runs")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", type=Path, help="write the figures as JSON")
    args = ap.parse_args(argv)
    cfg, repeats = (SMOKE, 2) if args.smoke else (FULL, args.repeats)
    result = measure(cfg, repeats)
    print(f"worst overshoot {result['worst_overshoot_s']:+.2f} s (target <= "
          f"{TARGET_S} s: {'met' if result['met'] else 'NOT met'}); "
          f"orphaned processes: {result['orphans']}")
    if args.out:
        args.out.write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
