"""Run every benchmark problem and scaled family, and report time, growth and memory.

Every run is a whole process (`python -m tasp_cli.cli plan PROBLEM --seed N --format
json`), as a user or a CI pipeline sees it. Per run: success, wall time (start-up
included), the planner's time per phase (from the plan's statistics), plan length,
task plans tried, facts learned, and peak memory (the maximum resident set of the
process tree, from `wait4`, so Fast Downward's processes count).

Per problem: success count, median and spread of wall time, median phases. Per family
(generated into a temporary folder by `benchmarks/gen/<family>.py`): the same per
size, and the slope of log(planning time) against log(size + offset), fitted by least
squares over the medians. *Planning time* is the sum of the planner's phases (task
compilation, task planning, refinement motion, blame): the process start-up and the
one-off imports are left out because, being constant, they would flatten the slope and
hide growth. The slope is also given for whole-process wall time, for comparison.

    python benchmarks/run_all.py [--quick] [--seeds 5] [--out FILE] [--only NAME ...]

`--quick` runs a subset (fewer seeds, the families' QUICK_SIZES) meant to finish in
about two minutes; CI runs it and reports its figures, never asserting them (a missed
speed target is a figure). Exit 0 when every instance solved; 1 when one failed to
solve or its process crashed (named on stderr, the figures still written); 2 on bad
options.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

#: The fixed problems, with the whole-process median wall-time target (s) of issue 17
#: (issue 7's for packed_blocks).
PROBLEMS: dict[str, tuple[Path, float | None]] = {
    "kuka_cook": (ROOT / "problems" / "bench" / "kuka_cook.yaml", 0.5),
    "packed_blocks": (ROOT / "problems" / "bench" / "packed_blocks.yaml", 7.0),
    # issue 17: at most 0.1 x PDDLStream's median on its packed problem (56 s)
    "packed_pr2like": (ROOT / "problems" / "bench" / "packed_pr2like.yaml", 5.6),
    "spot_erase_board": (ROOT / "problems" / "spot_erase_board.yaml", 1.0),
    "bimanual_peanut_butter": (ROOT / "problems" / "bimanual_peanut_butter.yaml", 1.0),
}
QUICK_PROBLEMS = ("kuka_cook", "packed_blocks")
FAMILIES = ("rooms", "clutter", "packed", "pr2like", "assignment")
SLOPE_TARGET = 1.1          # issue 17: log-log slope of planning time
RUN_TIMEOUT_S = {"full": 600.0, "quick": 120.0}
#: extra options for every `tasp plan` run (--plan-args), e.g. ["--replan", "root"]
PLAN_ARGS: list[str] = []


@dataclass(frozen=True)
class Job:
    """One planning process to run: which problem, which seed, where its bundle goes."""

    problem: Path
    seed: int
    out: Path


def run_process(cmd: list[str], timeout_s: float) -> tuple[int, str, str, float, int, float]:
    """Run `cmd`; return (exit, stdout, stderr, wall s, peak RSS of the tree in KiB, CPU s
    of the tree: user + system, what a shared machine inflates least).

    The process runs as `tasp batch` runs an item (`tasp_cli/batch/process.py`): its
    own session, killed with its children at the deadline, and its resource use from
    `wait4`, which counts the descendants it waited for (Fast Downward's translator and
    search) and which `resource.getrusage` cannot attribute to one run.
    """
    from tasp_cli.batch.process import run_process as run_isolated

    res = run_isolated(cmd, timeout_s=timeout_s, cwd=ROOT)
    return (res.exit_code, res.stdout, res.stderr, res.wall_s,
            round(res.peak_rss_mib * 1024), res.cpu_s)


def run_plan(job: Job, timeout_s: float) -> dict[str, Any]:
    """Plan one problem with one seed in its own process and collect its figures."""
    cmd = [sys.executable, "-m", "tasp_cli.cli", "plan", str(job.problem), "-o", str(job.out),
           "--seed", str(job.seed), "--format", "json", *PLAN_ARGS]
    code, out, err, wall, rss_kib, cpu = run_process(cmd, timeout_s)
    rec: dict[str, Any] = {"seed": job.seed, "exit": code, "wall_s": round(wall, 3),
                           "cpu_s": round(cpu, 3), "load_1min": round(os.getloadavg()[0], 2),
                           "peak_rss_mib": round(rss_kib / 1024, 1)}
    if code != 0:
        lines = [ln for ln in err.strip().splitlines() if ln.strip()]
        rec["error"] = lines[-1] if lines else f"exit {code}"
        if wall >= timeout_s:
            rec["error"] = f"killed after the harness's {timeout_s:g} s limit"
        return rec
    summary = json.loads(out)["data"]
    st = summary["statistics"]
    phases = {k: float(v) for k, v in st.get("phases_s", {}).items()}
    rec.update(steps=summary["length"], task_plans=st["task_plans"], facts=st["facts"],
               phases_s=phases, planning_s=round(sum(phases.values()), 4),
               in_process_s=st["wall_s"], startup_s=round(wall - st["wall_s"], 3))
    return rec


def _median(values: list[float]) -> float | None:
    return round(statistics.median(values), 4) if values else None


def summarize(name: str, runs: list[dict[str, Any]], target_s: float | None) -> dict[str, Any]:
    """Medians and spread over the seeds of one problem (or one family member)."""
    ok = [r for r in runs if r["exit"] == 0]
    walls = sorted(r["wall_s"] for r in runs)
    phases = {k: _median([r["phases_s"].get(k, 0.0) for r in ok])
              for k in sorted({k for r in ok for k in r["phases_s"]})}
    med = _median(walls)
    res: dict[str, Any] = {
        "name": name, "runs": len(runs), "solved": len(ok),
        "wall_median_s": med, "wall_min_s": walls[0] if walls else None,
        "cpu_median_s": _median([r["cpu_s"] for r in runs]),
        "wall_max_s": walls[-1] if walls else None,
        "planning_median_s": _median([r["planning_s"] for r in ok]),
        "startup_median_s": _median([r["startup_s"] for r in ok]),
        "phases_median_s": phases,
        "steps_median": _median([r["steps"] for r in ok]),
        "task_plans_median": _median([r["task_plans"] for r in ok]),
        "facts_median": _median([r["facts"] for r in ok]),
        "peak_rss_max_mib": max((r["peak_rss_mib"] for r in runs), default=None),
        "errors": sorted({r["error"] for r in runs if "error" in r}),
        "per_run": runs,
    }
    if target_s is not None:
        res["target_wall_s"] = target_s
        res["meets_target"] = bool(ok) and len(ok) == len(runs) and med is not None \
            and med <= target_s
    return res


def loglog_slope(points: list[tuple[float, float]]) -> float | None:
    """Least-squares slope of log(y) against log(x); None with fewer than two sizes."""
    pts = [(math.log(x), math.log(y)) for x, y in points if x > 0 and y and y > 0]
    if len(pts) < 2:
        return None
    mx = statistics.fmean(p[0] for p in pts)
    my = statistics.fmean(p[1] for p in pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    if sxx == 0:
        return None
    return round(sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx, 3)


def load_family(name: str) -> ModuleType:
    """`benchmarks/gen/<name>.py`, through families.py (the one place that imports them)."""
    spec = importlib.util.spec_from_file_location("tasp_bench_families",
                                                  Path(__file__).resolve().parent
                                                  / "families.py")
    assert spec and spec.loader
    families = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = families
    spec.loader.exec_module(families)
    mod: ModuleType = families.load(name)
    return mod


def run_problem(name: str, problem: Path, seeds: range, tmp: Path,
                target_s: float | None, timeout_s: float) -> dict[str, Any]:
    if not problem.is_file():
        raise SystemExit(f"error: benchmark problem {problem} not found")
    runs = [run_plan(Job(problem, s, tmp / f"{name}-s{s}"), timeout_s) for s in seeds]
    return summarize(name, runs, target_s)


def run_family(mod: ModuleType, sizes: tuple[int, ...], seeds: range,
               tmp: Path, timeout_s: float) -> dict[str, Any]:
    members = []
    for size in sizes:
        folder = tmp / f"{mod.NAME}-{size}"
        folder.mkdir()
        problem = Path(mod.write(size, folder))
        runs = [run_plan(Job(problem, s, folder / f"bundle-s{s}"), timeout_s) for s in seeds]
        member = summarize(f"{mod.NAME}[{size}]", runs, None)
        member["size"] = size
        members.append(member)
        _progress(member)
    off = int(mod.SIZE_OFFSET)
    solved_all = all(m["solved"] == m["runs"] for m in members)
    slope = loglog_slope([(m["size"] + off, m["planning_median_s"]) for m in members
                          if m["solved"]])
    wall_slope = loglog_slope([(m["size"] + off, m["wall_median_s"]) for m in members
                               if m["solved"]])
    cpu_slope = loglog_slope([(m["size"] + off, m["cpu_median_s"]) for m in members
                              if m["solved"]])
    return {"family": mod.NAME, "sizes": list(sizes), "size_offset": off,
            "all_solved": solved_all, "slope_planning": slope, "slope_wall": wall_slope,
            "slope_cpu": cpu_slope,
            "slope_target": SLOPE_TARGET,
            "meets_target": solved_all and slope is not None and slope <= SLOPE_TARGET,
            "members": members}


def precompile() -> bool:
    """Byte-compile tasp_cli, as `pip install` does for an installed package.

    Why: an editable checkout gets its `.pyc` files on first import, unless
    PYTHONDONTWRITEBYTECODE is set (it is on this sandbox's machines), and then every
    run compiles ~70 modules from source again (~0.1 s) — a cost no installed tasp
    pays. `compileall` writes the cache regardless of that variable; the runs only
    read it. `--no-bytecode` skips this, to measure the uncached case.
    """
    import compileall

    return bool(compileall.compile_dir(str(ROOT / "tasp_cli"), quiet=1))


def startup_figures(reps: int) -> dict[str, Any]:
    """Median wall time of `tasp --version` and `tasp validate` on the Spot problem."""
    py = sys.executable
    # the console script's module (tasp_cli.entry), as `tasp` runs
    probes = {"version": [py, "-m", "tasp_cli.entry", "--version"],
              "validate_spot": [py, "-m", "tasp_cli.entry", "validate",
                                str(ROOT / "problems" / "spot_erase_board.yaml")]}
    targets = {"version": 0.1, "validate_spot": 0.3}           # issue 17
    res: dict[str, Any] = {}
    for key, cmd in probes.items():
        runs = [run_process(cmd, 60) for _ in range(reps)]
        walls = [r[3] for r in runs]
        med = round(statistics.median(walls), 3)
        res[key] = {"median_s": med, "min_s": round(min(walls), 3),
                    "cpu_median_s": round(statistics.median(r[5] for r in runs), 3),
                    "target_s": targets[key],
                    "meets_target": med <= targets[key]}
    return res


def _fmt(v: float | None, spec: str = ".2f") -> str:
    return "-" if v is None else format(v, spec)


def _progress(r: dict[str, Any]) -> None:
    print(f"  {r['name']:<26} {r['solved']}/{r['runs']} solved, median "
          f"{_fmt(r['wall_median_s'])} s", file=sys.stderr, flush=True)


def print_table(report: dict[str, Any]) -> None:
    print(f"{'problem':<26} {'ok':>5} {'median s':>9} {'min-max s':>12} {'plan s':>7} "
          f"{'start s':>7} {'steps':>6} {'plans':>6} {'facts':>6} {'MiB':>6}  target")
    rows = list(report["problems"]) + [m for f in report["families"] for m in f["members"]]
    for r in rows:
        target = ""
        if "target_wall_s" in r:
            target = f"<= {r['target_wall_s']} s: {'met' if r['meets_target'] else 'MISSED'}"
        print(f"{r['name']:<26} {r['solved']:>2}/{r['runs']:<2} {_fmt(r['wall_median_s']):>9} "
              f"{_fmt(r['wall_min_s']):>5}-{_fmt(r['wall_max_s']):<6} "
              f"{_fmt(r['planning_median_s']):>7} {_fmt(r['startup_median_s']):>7} "
              f"{_fmt(r['steps_median'], '.0f'):>6} {_fmt(r['task_plans_median'], '.0f'):>6} "
              f"{_fmt(r['facts_median'], '.0f'):>6} {_fmt(r['peak_rss_max_mib'], '.0f'):>6}  "
              f"{target}")
        for e in r["errors"]:
            print(f"{'':<26} error: {e}")
    for f in report["families"]:
        print(f"family {f['family']:<10} sizes {f['sizes']} (+{f['size_offset']}): slope of "
              f"log(planning time) {_fmt(f['slope_planning'], '.2f')} (whole process "
              f"{_fmt(f['slope_wall'], '.2f')}, CPU {_fmt(f.get('slope_cpu'), '.2f')}), "
              f"all solved: {f['all_solved']}; target slope "
              f"<= {f['slope_target']}: {'met' if f['meets_target'] else 'MISSED'}")
    for key, s in report["startup"].items():
        print(f"start-up {key:<14} median {s['median_s']:.3f} s (min {s['min_s']:.3f}); "
              f"target <= {s['target_s']} s: {'met' if s['meets_target'] else 'MISSED'}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a subset for CI (~2 minutes)")
    ap.add_argument("--seeds", type=int, help="seeds per problem (default 5, quick 2)")
    ap.add_argument("--out", type=Path, help="write every figure as JSON to this file")
    ap.add_argument("--startup-reps", type=int, help="runs of each start-up probe "
                    "(default 7, quick 3)")
    ap.add_argument("--no-bytecode", action="store_true",
                    help="do not byte-compile tasp_cli first (see precompile())")
    ap.add_argument("--only", nargs="+", metavar="NAME",
                    help=f"problems and families to run: {', '.join([*PROBLEMS, *FAMILIES])}")
    ap.add_argument("--plan-args", default="", metavar="ARGS",
                    help="extra options for every run, e.g. --plan-args='--replan root'")
    ap.add_argument("--max-size", type=int, help="run family sizes up to this one only")
    ap.add_argument("--sizes", type=_sizes, metavar="N,N,...",
                    help="the family sizes to run instead of each family's SIZES (any size "
                    "its generator accepts, e.g. --only rooms --sizes 2,4,8,16,32)")
    args = ap.parse_args(argv)
    PLAN_ARGS[:] = args.plan_args.split()
    names = args.only or ([*QUICK_PROBLEMS, *FAMILIES] if args.quick
                          else [*PROBLEMS, *FAMILIES])
    unknown = [n for n in names if n not in PROBLEMS and n not in FAMILIES]
    if unknown:
        ap.error(f"unknown problem or family: {', '.join(unknown)}")
    n_seeds = args.seeds if args.seeds is not None else (2 if args.quick else 5)
    seeds = range(n_seeds)
    family_seeds = range(1 if args.quick else min(n_seeds, 3))
    timeout_s = RUN_TIMEOUT_S["quick" if args.quick else "full"]
    bytecode = False if args.no_bytecode else precompile()
    t0 = time.perf_counter()
    report: dict[str, Any] = {"benchmark": "run_all", "quick": args.quick, "seeds": n_seeds,
                              "bytecode": bytecode,
                              "machine": {"cpus": os.cpu_count(), "python": sys.version.split()[0]},
                              "problems": [], "families": []}
    with tempfile.TemporaryDirectory(prefix="tasp-bench-") as tmp_s:
        tmp = Path(tmp_s)
        for name in names:
            if name in PROBLEMS:
                problem, target = PROBLEMS[name]
                r = run_problem(name, problem, seeds, tmp, target, timeout_s)
                _progress(r)
                report["problems"].append(r)
        for name in names:
            if name in FAMILIES:
                mod = load_family(name)
                given = args.sizes or (mod.QUICK_SIZES if args.quick else mod.SIZES)
                sizes = tuple(n for n in given if args.max_size is None or n <= args.max_size)
                report["families"].append(run_family(mod, sizes, family_seeds, tmp, timeout_s))
    reps = args.startup_reps if args.startup_reps is not None else (3 if args.quick else 7)
    report["startup"] = startup_figures(max(1, reps))
    report["harness_wall_s"] = round(time.perf_counter() - t0, 1)
    print_table(report)
    print(f"harness wall time {report['harness_wall_s']} s; tasp_cli byte-compiled first: "
          f"{report['bytecode']}")
    if args.out:
        tmp_out = args.out.with_name(args.out.name + ".tmp")
        tmp_out.write_text(json.dumps(report, indent=1) + "\n")
        os.replace(tmp_out, args.out)
    return unsolved_exit(report)


def _sizes(text: str) -> tuple[int, ...]:
    try:
        out = tuple(int(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of sizes: {text!r}"
                                         ) from None
    if not out:
        raise argparse.ArgumentTypeError("no sizes given")
    return out


def unsolved_exit(report: dict[str, Any]) -> int:
    """1 when an instance failed to solve (or its run crashed), else 0.

    Why this and not the targets: speed figures vary with the machine and its load, so
    they are reported, never asserted; an instance that no longer solves is a defect.
    """
    rows = list(report["problems"]) + [m for f in report["families"] for m in f["members"]]
    bad = [r for r in rows if r["solved"] < r["runs"]]
    for r in bad:
        print(f"UNSOLVED {r['name']}: {r['runs'] - r['solved']} of {r['runs']} run(s) failed: "
              + "; ".join(r["errors"]), file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
