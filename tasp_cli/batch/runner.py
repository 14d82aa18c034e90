"""Run one item where a worker stands: ``tasp plan`` in a process, then ``tasp simulate``
once per perturbation, and return its row of the results table.

Why the row is built here and not by the coordinator: on Ray the item runs on another
machine, and its row travels back through the object store; the coordinator never reads
a worker's files. Only the bundle is written to the (shared) run directory.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import sys
import threading
from pathlib import Path
from typing import Any

from tasp_cli import __version__
from tasp_cli.batch.items import Item, canonical
from tasp_cli.batch.process import ProcessResult, run_process
from tasp_cli.batch.table import Status

#: tasp's documented exit codes, as item statuses.
_BY_EXIT = {0: Status.OK, 1: Status.INTERNAL_ERROR, 2: Status.INVALID_INPUT,
            3: Status.NO_TASK_PLAN, 4: Status.NO_REFINEMENT, 5: Status.TIME_LIMIT}


def _tasp() -> list[str]:
    return [sys.executable, "-m", "tasp_cli.cli"]


def plan_command(item: Item, bundle: Path) -> list[str]:
    opts = item.plan
    cmd = [*_tasp(), "plan", item.problem, "-o", str(bundle), "--seed", str(item.seed),
           "--format", "json"]
    if opts.get("time_limit") is not None:
        cmd += ["--time-limit", repr(float(opts["time_limit"]))]
    if opts.get("anytime"):
        cmd.append("--anytime")
    if opts.get("learning") is False:
        cmd.append("--no-learning")
    if opts.get("storyboard"):
        cmd.append("--storyboard")
    return cmd


def simulate_command(item: Item, bundle: Path, perturb: float, record: Path | None
                     ) -> list[str]:
    cmd = [*_tasp(), "simulate", str(bundle), "--perturb", repr(float(perturb)),
           "--seed", str(item.seed), "--format", "json"]
    sim = item.simulate or {}
    if sim.get("obs_noise") is not None:
        cmd += ["--obs-noise", repr(float(sim["obs_noise"]))]
    if record is not None:
        cmd += ["--record", str(record)]
    return cmd


def status_of(res: ProcessResult) -> Status:
    if res.killed:
        return Status.KILLED
    if res.stopped:
        return Status.STOPPED
    return _BY_EXIT.get(res.exit_code, Status.CRASHED)


def error_of(res: ProcessResult, timeout_s: float) -> str | None:
    """One line saying why a process failed: tasp's own last message, or what ended it."""
    if res.killed:
        return f"killed by the batch after its {timeout_s:g} s timeout"
    if res.exit_code < 0:
        return f"ended by signal {-res.exit_code}"
    if res.exit_code == 0:
        return None
    lines = [ln.strip() for ln in res.stderr.splitlines() if ln.strip()]
    return lines[-1][:2000] if lines else f"exit {res.exit_code}"


def bundle_hash(bundle: Path) -> str | None:
    """SHA-256 over the hashes of every file of the bundle but ``bundle.json`` (which
    holds timings): equal hashes mean byte-identical plans, PDDL, facts and inputs."""
    try:
        files = json.loads((bundle / "bundle.json").read_text())["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return hashlib.sha256(canonical(files).encode()).hexdigest()


def _log(run_dir: Path, item: Item, name: str, res: ProcessResult) -> None:
    """Keep each process's stderr beside the bundle: the whole story of a failure."""
    path = run_dir / "logs" / item.slug / f"{name}.log"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(res.stderr)


def run_item(item: Item, run_dir: str, stop: threading.Event | None = None
             ) -> dict[str, Any]:
    """Plan and simulate ``item``; its row. Never raises for the item's own outcome."""
    root = Path(run_dir)
    bundle = root / "bundles" / item.slug
    bundle.parent.mkdir(parents=True, exist_ok=True)
    for partial in bundle.parent.glob(f".{item.slug}.*.partial"):  # a killed earlier try
        shutil.rmtree(partial, ignore_errors=True)
    lim = item.limits
    res = run_process(plan_command(item, bundle), timeout_s=lim.timeout_s,
                      memory_mib=lim.memory_mib, stop=stop)
    _log(root, item, "plan", res)
    row = base_row(item)
    status = status_of(res)
    row.update(exit_code=res.exit_code, status=str(status),
               error=error_of(res, lim.timeout_s), wall_s=round(res.wall_s, 3),
               cpu_s=round(res.cpu_s, 3), peak_rss_mib=round(res.peak_rss_mib, 1))
    if status is not Status.OK:
        return row
    try:
        summary = json.loads(res.stdout)["data"]     # the result document (docs/cli.md)
        st = summary["statistics"]
    except (ValueError, KeyError, TypeError):
        row.update(status=str(Status.INTERNAL_ERROR),
                   error="tasp plan exited 0 without its JSON summary on stdout")
        return row
    row.update(problem_name=summary["problem"], steps=summary["length"],
               task_plans=st["task_plans"], facts=st["facts"],
               phases_s={k: float(v) for k, v in st.get("phases_s", {}).items()},
               bundle=f"bundles/{item.slug}", bundle_hash=bundle_hash(bundle))
    if item.simulate is None:
        return row
    runs = [_simulate(item, root, bundle, p, stop) for p in item.perturbations]
    row["simulate"] = [r for r, _ in runs]
    for _, sres in runs:
        row["wall_s"] = round(row["wall_s"] + sres.wall_s, 3)
        row["cpu_s"] = round(row["cpu_s"] + sres.cpu_s, 3)
        row["peak_rss_mib"] = max(row["peak_rss_mib"], round(sres.peak_rss_mib, 1))
    first_bad = next((r for r in row["simulate"] if r["status"] != "success"), None)
    if first_bad is not None:
        stopped = first_bad["status"] == str(Status.STOPPED)
        row["status"] = str(Status.STOPPED if stopped else Status.SIM_FAILED)
        row["error"] = f"simulate --perturb {first_bad['perturb']:g}: {first_bad['message']}"
    return row


def _simulate(item: Item, root: Path, bundle: Path, perturb: float,
              stop: threading.Event | None) -> tuple[dict[str, Any], ProcessResult]:
    record = None
    if (item.simulate or {}).get("record"):
        record = root / "records" / item.slug / f"perturb-{perturb:g}"
    lim = item.limits
    res = run_process(simulate_command(item, bundle, perturb, record),
                      timeout_s=lim.timeout_s, memory_mib=lim.memory_mib, stop=stop)
    _log(root, item, f"simulate-{perturb:g}", res)
    out: dict[str, Any] = {"perturb": float(perturb), "exit_code": res.exit_code,
                           "status": None, "failed_step": None, "message": None,
                           "wall_s": round(res.wall_s, 3)}
    try:
        doc = json.loads(res.stdout) if res.exit_code in (0, 4) else None
    except ValueError:
        doc = None
    if doc is not None and isinstance(doc.get("data"), dict):
        report = doc["data"]
        out.update(status=report["status"], failed_step=report["failed_step"],
                   message=doc["message"])
    else:
        out.update(status=str(status_of(res)), message=error_of(res, lim.timeout_s))
    return out, res


def base_row(item: Item) -> dict[str, Any]:
    """Every column, empty: a row has the same keys whatever happened to its item."""
    return {"key": item.key, "problem": item.display, "problem_name": None,
            "seed": item.seed, "options": item.options_json, "exit_code": None,
            "status": None, "error": None, "steps": None, "task_plans": None,
            "facts": None, "phases_s": None, "wall_s": None, "cpu_s": None,
            "peak_rss_mib": None, "bundle": None, "bundle_hash": None, "simulate": None,
            "tasp_version": __version__}
