"""Benchmark what timed trajectories cost and what `tasp export` writes.

Per problem (planned once, seed 0): plan.json's size and trajectory points, the time
``motion/timing.py`` takes to re-time every segment of the bundle in-process (median of
``--repeat``), and `tasp export --to ros2` and `--to foxglove` as whole processes (wall
and CPU, user + sys, median of ``--repeat``) with the sizes of what they write; and the
import time of ruckig (``python -X importtime``). Prints a table; ``--out FILE`` writes
every figure as JSON. Figures are reported, never asserted.

    python benchmarks/export.py [--problems spot kuka] [--repeat 3] [--out export.json]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = {"spot": ROOT / "problems" / "spot_erase_board.yaml",
            "kuka": ROOT / "problems" / "bench" / "kuka_cook.yaml"}


def _timed(cmd: list[str]) -> tuple[float, float, int]:
    """Wall and CPU (user + sys of the child) seconds and the exit code."""
    before = os.times()
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    wall = time.perf_counter() - t0
    after = os.times()
    cpu = (after.children_user - before.children_user) + (after.children_system
                                                          - before.children_system)
    return wall, cpu, proc.returncode


def _size(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def retime_s(bundle: Path, repeat: int) -> float:
    """Median seconds to time every segment of the bundle again (motion/timing.py)."""
    import numpy as np

    from tasp_cli.motion.space import JointSpace
    from tasp_cli.motion.timing import time_parameterize

    plan = json.loads((bundle / "plan.json").read_text())
    segs = [s for st in plan["steps"] for s in st["segments"] if len(s["points"]) > 1]
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for s in segs:
            n = len(s["joint_names"])
            q = np.array([p["positions"] for p in s["points"]])
            space = JointSpace(tuple(s["joint_names"]), np.full(n, -1e3), np.full(n, 1e3))
            time_parameterize(space, q, np.ones(n), amax=np.ones(n))
        runs.append(time.perf_counter() - t0)
    return statistics.median(runs)


def ruckig_import_ms() -> float:
    out = subprocess.run([sys.executable, "-X", "importtime", "-c", "import ruckig"],
                         capture_output=True, text=True).stderr
    line = [x for x in out.splitlines() if re.search(r"\|\s+ruckig$", x)][-1]
    return int(line.split("|")[1]) / 1000


def bench(name: str, problem: Path, repeat: int, tmp: Path) -> dict[str, Any]:
    bundle = tmp / name
    tasp = [sys.executable, "-m", "tasp_cli.cli"]
    wall, cpu, code = _timed([*tasp, "plan", str(problem), "-o", str(bundle)])
    if code != 0:
        return {"problem": name, "plan_exit": code}
    plan = json.loads((bundle / "plan.json").read_text())
    rec: dict[str, Any] = {
        "problem": name, "plan_wall_s": round(wall, 3), "plan_cpu_s": round(cpu, 3),
        "plan_json_bytes": (bundle / "plan.json").stat().st_size,
        "points": sum(len(s["points"]) for st in plan["steps"] for s in st["segments"]),
        "retime_s": round(retime_s(bundle, repeat), 4)}
    for to in ("ros2", "foxglove"):
        walls, cpus = [], []
        for k in range(repeat):
            out = tmp / f"{name}-{to}-{k}"
            w, c, code = _timed([*tasp, "export", str(bundle), "--to", to, "-o", str(out)])
            if code != 0:
                rec[f"{to}_exit"] = code
                break
            walls.append(w)
            cpus.append(c)
            rec[f"{to}_bytes"] = _size(out)
        if walls:
            rec[f"{to}_wall_s"] = round(statistics.median(walls), 3)
            rec[f"{to}_cpu_s"] = round(statistics.median(cpus), 3)
    return rec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", nargs="+", default=list(PROBLEMS), choices=list(PROBLEMS))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        rows = [bench(n, PROBLEMS[n], args.repeat, Path(tmp)) for n in args.problems]
    doc = {"ruckig_import_ms": ruckig_import_ms(), "problems": rows}
    for r in rows:
        print(" ".join(f"{k}={v}" for k, v in r.items()))
    print(f"ruckig import: {doc['ruckig_import_ms']:.1f} ms")
    if args.out:
        args.out.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
    failed = any("plan_exit" in r or "ros2_exit" in r or "foxglove_exit" in r for r in rows)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
