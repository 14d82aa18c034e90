"""Run every benchmark script once in a smoke mode (smallest size, one seed): CI's guard
against scripts that rot.

Why: a benchmark nobody runs breaks silently (an API it calls changes, a query loses its
goal) and is found broken the day its figures are needed. Each script here runs with
arguments that make it small; its figures are printed, never asserted. A run fails the
smoke when it exits with a code the script does not use for "a target was missed", or
prints a Python traceback. A script in benchmarks/ without an entry below fails too, so
a new script cannot be forgotten.

    python benchmarks/smoke.py [--only NAME...]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: script -> (argument lists, one run each; exit codes that are not failures). "{tmp}"
#: is a fresh folder. A missed target is exit 1 for checker.py and simulate.py.
SMOKE: dict[str, tuple[list[list[str]], set[int]]] = {
    "checker.py": ([["--n", "200"]], {0, 1}),
    "families.py": ([["--list"], *([f, "--size", str(s), "--out", f"{{tmp}}/{f}"]
                                   for f, s in (("rooms", 2), ("clutter", 0), ("packed", 1),
                                                ("pr2like", 1)))],
                    {0}),
    "motion.py": ([["--seeds", "1", "--no-checker"]], {0}),
    "plan.py": ([["--seeds", "1"]], {0}),
    "simulate.py": ([["--seeds", "1", "--jobs", "1"]], {0, 1}),
    "task_level.py": ([["--repeat", "1"]], {0}),
    "batch.py": ([["--quick", "--out", "{tmp}/batch.json"]], {0}),
    "time_limit.py": ([["--smoke", "--out", "{tmp}/time_limit.json"]], {0}),
    "learn_envelope.py": ([["--smoke", "--work", "{tmp}/learn", "--out", "{tmp}/learn.json"]],
                          {0}),
    "export.py": ([["--problems", "kuka", "--repeat", "1", "--out", "{tmp}/export.json"]], {0}),
}
#: run by .ci/run itself, as `run_all.py --quick` (its smoke mode), and this file
ELSEWHERE = {"run_all.py", "smoke.py"}


def run(script: str, tmp: Path) -> list[str]:
    """Run ``script``'s smoke invocations; return what went wrong (empty: fine)."""
    arg_lists, ok = SMOKE[script]
    problems = []
    for k, args in enumerate(arg_lists):
        folder = tmp / f"{Path(script).stem}-{k}"
        folder.mkdir()
        argv = [a.replace("{tmp}", str(folder)) for a in args]
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, str(HERE / script), *argv], cwd=folder,
                              capture_output=True, text=True, timeout=1800)
        wall = time.perf_counter() - t0
        sys.stdout.write(proc.stdout)
        line = f"smoke {script} {' '.join(argv)}: exit {proc.returncode}, {wall:.1f} s"
        print(line, file=sys.stderr, flush=True)
        if proc.returncode not in ok or "Traceback (most recent call last)" in proc.stderr:
            tail = "\n".join(proc.stderr.strip().splitlines()[-6:])
            problems.append(f"{line}\n{tail}")
    return problems


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="+", metavar="SCRIPT", help="run only these scripts")
    args = ap.parse_args(argv)
    scripts = sorted(p.name for p in HERE.glob("*.py"))
    missing = [s for s in scripts if s not in SMOKE and s not in ELSEWHERE]
    if missing:
        print(f"error: no smoke entry for {', '.join(missing)} (add one to SMOKE in "
              f"{Path(__file__).name})", file=sys.stderr)
        return 1
    chosen = [s for s in SMOKE if not args.only or s in args.only]
    failures: list[str] = []
    with tempfile.TemporaryDirectory(prefix="tasp-smoke-") as tmp:
        for script in chosen:
            failures += run(script, Path(tmp))
    if failures:
        print(f"\n{len(failures)} benchmark smoke run(s) failed:\n" + "\n\n".join(failures),
              file=sys.stderr)
        return 1
    print(f"benchmark smoke: {len(chosen)} script(s) ran", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
