"""Task-level benchmark: compile and solve the shipped scenarios with every planner.

Prints a table (median of --repeat runs, default 5) of compile time, solve time, plan
length and planner calls for each scenario and planner; --out FILE also writes it as JSON.
Scenarios: both shipped problems, and Spot with the open-door obstruction fact (the
non-monotonic plan). Planners: our direct Fast Downward driver (auto, fd-opt,
lama-first) and unified-planning's OneshotPlanner (fast-downward-opt, fast-downward,
pyperplan when installed). Runs are in-process after one warm-up, so the numbers are
steady-state; the one-off cost of creating unified-planning's environment (which a CLI
call through OneshotPlanner pays) is measured in a fresh interpreter and printed apart.

Usage: python benchmarks/task_level.py [--repeat 5] [--out results.json]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tasp_cli.manifest.load import load_problem  # noqa: E402
from tasp_cli.symbolic.obstruction import ObstructionFact  # noqa: E402
from tasp_cli.symbolic.task import TaskProblem  # noqa: E402

SCENARIOS = {
    "spot": (ROOT / "problems" / "spot_erase_board.yaml", ()),
    "spot+door-fact": (ROOT / "problems" / "spot_erase_board.yaml",
                       (ObstructionFact("d1", "open", "model", "Erase", ("b1", "e1")),)),
    "bimanual": (ROOT / "problems" / "bimanual_peanut_butter.yaml", ()),
}
DRIVER = ["auto", "fd-opt", "lama-first"]
ONESHOT = ["fast-downward-opt", "fast-downward", "pyperplan"]


def _planners() -> list[tuple[str, str]]:
    out = [(p, "driver") for p in DRIVER]
    for p in ONESHOT:
        if p != "pyperplan" or importlib.util.find_spec("up_pyperplan") is not None:
            out.append((p, "oneshot"))
    return out


def _once(lp: Any, facts: tuple[ObstructionFact, ...], planner: str) -> dict[str, Any]:
    tp = TaskProblem.from_loaded(lp)
    for fact in facts:
        tp.add_fact(fact)
    result = tp.solve(planner)
    if not result.solved:
        raise SystemExit(f"{planner}: {result.status}: {result.reason}")
    return {"compile_s": result.stats.compile_s, "solve_s": result.stats.solve_s,
            "length": len(result.plan), "calls": result.stats.calls,
            "optimal": result.stats.optimal,
            "shortened_from": result.stats.shortened_from}


def _median(runs: list[dict[str, Any]], key: str) -> Any:
    return statistics.median(r[key] for r in runs)


def up_environment_s() -> float:
    """Seconds to create unified-planning's environment in a fresh interpreter."""
    code = ("import time; t = time.perf_counter(); "
            "from unified_planning.environment import get_environment; get_environment(); "
            "print(time.perf_counter() - t)")
    times = [float(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                  text=True, check=True).stdout) for _ in range(3)]
    return statistics.median(times)


def run(repeat: int) -> dict[str, Any]:
    rows = []
    for scenario, (path, facts) in SCENARIOS.items():
        lp = load_problem(path)
        for planner, route in _planners():
            _once(lp, facts, planner)  # warm-up: imports, caches
            runs = [_once(lp, facts, planner) for _ in range(repeat)]
            rows.append({"scenario": scenario, "planner": planner, "route": route,
                         "compile_s": _median(runs, "compile_s"),
                         "solve_s": _median(runs, "solve_s"),
                         "length": _median(runs, "length"),
                         "calls": _median(runs, "calls"),
                         "optimal": all(r["optimal"] for r in runs),
                         "shortened_from": runs[0]["shortened_from"]})
    return {"repeat": repeat, "python": sys.version.split()[0],
            "up_environment_s": up_environment_s(), "rows": rows}


def table(data: dict[str, Any]) -> str:
    head = f"{'scenario':<16}{'planner':<19}{'route':<9}{'compile ms':>11}{'solve ms':>10}" \
           f"{'length':>8}{'calls':>7}  optimal  shortened from"
    lines = [head, "-" * len(head)]
    for r in data["rows"]:
        lines.append(f"{r['scenario']:<16}{r['planner']:<19}{r['route']:<9}"
                     f"{r['compile_s'] * 1000:>11.1f}{r['solve_s'] * 1000:>10.1f}"
                     f"{r['length']:>8}{r['calls']:>7}  {'yes' if r['optimal'] else 'no ':<7}"
                     f"  {r['shortened_from'] or ''}")
    lines.append(f"\nmedian of {data['repeat']} runs after one warm-up; creating "
                 "unified-planning's environment (paid once per process by the oneshot "
                 f"route) takes {data['up_environment_s'] * 1000:.0f} ms more")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", type=Path, help="also write the results as JSON")
    args = ap.parse_args()
    t0 = time.perf_counter()
    data = run(args.repeat)
    data["total_s"] = time.perf_counter() - t0
    print(table(data))
    if args.out:
        args.out.write_text(json.dumps(data, indent=2) + "\n")


if __name__ == "__main__":
    main()
