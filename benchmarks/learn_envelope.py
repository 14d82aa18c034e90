"""Learned envelopes against hand-written ones, on the Spot scenario.

1. Plan the Spot problem (hand-written manifest) and simulate the bundle under
   perturbation with ``--explore`` on CloseDoor and Erase, recording demonstrations.
2. Learn both skills' envelopes (``tasp learn-envelope``) and write them into a copy of
   manifests/spot.yaml (``--merge``), with the problem copied beside it.
3. Plan the copy: it must give the same skill sequence; simulate it over perturbed
   seeds and count the runs where the goal holds (the hand-written bundle alike).

It prints, and writes as JSON, the coverage figures of each fit, the volume of each
learned initiation region and sweep against the hand-written ones, and the plan and
simulate results. Every run is seeded: the same arguments give the same figures.

    python benchmarks/learn_envelope.py [--runs 200] [--seeds 20] [--out result.json]
        [--jobs 2] [--top-up N] [--work DIR]
    python benchmarks/learn_envelope.py --smoke      # 6 runs, 2 seeds: the pipeline only

``--jobs`` runs simulations in that many processes; each recording run writes its own
file under ``DIR/demos.runs/<plan and settings>/SEED.jsonl`` (kept: a rerun takes the
runs already there), joined in seed order, so the figures do not depend on it.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

SKILLS = ("CloseDoor", "Erase")
PROBLEM = ROOT / "problems" / "spot_erase_board.yaml"
MANIFEST = ROOT / "manifests" / "spot.yaml"


def plan(problem: Path, out: Path, seed: int = 0) -> Any:
    from tasp_cli.refine.run import PlanRequest, run
    from tasp_cli.refine.settings import RefineSettings

    return run(PlanRequest(problem=problem, out=out, settings=RefineSettings(seed=seed)))


def simulate(bundle: Path, seed: int, perturb: float, **kw: Any) -> Any:
    from tasp_cli.simulate.run import simulate as run_sim
    from tasp_cli.simulate.settings import Perturbation, SimulateRequest

    return run_sim(SimulateRequest(bundle=bundle, seed=seed,
                                   perturbation=Perturbation.from_sigma(perturb), **kw))


def _record_one(job: tuple[Path, Path, int, float, float, tuple[str, ...]]) -> float:
    """One recording simulation into its own file; its CPU seconds (user+sys), as
    measured when it ran (a file kept from an earlier run is not simulated again)."""
    bundle, out, seed, perturb, explore, skills = job
    cpu = out.with_suffix(".cpu")
    if out.is_file():   # not measured: nan, left out of the CPU figures
        return float(cpu.read_text()) if cpu.is_file() else math.nan
    t0 = time.process_time()
    tmp = out.with_suffix(".part.jsonl")
    if tmp.exists():
        tmp.unlink()
    simulate(bundle, seed, perturb, record_demos=tmp, explore=explore,
             explore_skills=frozenset(skills))
    spent = time.process_time() - t0
    cpu.write_text(f"{spent:.3f}\n")
    tmp.replace(out)
    return spent


def _runs_folder(demos: Path, bundle: Path, perturb: float, explore: float,
                 skills: tuple[str, ...]) -> Path:
    """Where each run's recording is kept, named by what decides its bytes: the plan,
    the perturbation, the exploration and the explored skills (with the seed, its file
    name). A rerun of the same recording (after an interruption, or with more runs)
    takes the runs already there instead of simulating them again."""
    import hashlib

    h = hashlib.sha256((bundle / "plan.json").read_bytes())
    h.update(json.dumps([perturb, explore, sorted(skills)]).encode())
    return demos.parent / f"{demos.stem}.runs" / h.hexdigest()[:12]


def _pool_map(fn: Any, jobs: list[Any], workers: int) -> list[Any]:
    """``fn`` over ``jobs`` in order, in ``workers`` processes (spawned: each has its own
    PyBullet); the results come back in job order whatever finishes first."""
    if workers <= 1:
        return [fn(j) for j in jobs]
    import multiprocessing as mp

    with mp.get_context("spawn").Pool(workers) as pool:
        return pool.map(fn, jobs, chunksize=1)


def _record_batch(bundle: Path, demos: Path, seeds: range, perturb: float, explore: float,
                  skills: tuple[str, ...], jobs: int) -> list[float]:
    """Simulations of ``seeds``, each recording into its own file, then the files joined
    onto ``demos`` in seed order; the CPU seconds of each."""
    parts = _runs_folder(demos, bundle, perturb, explore, skills)
    parts.mkdir(parents=True, exist_ok=True)
    work = [(bundle, parts / f"{seed}.jsonl", seed, perturb, explore, skills)
            for seed in seeds]
    cpu = _pool_map(_record_one, work, jobs)
    with open(demos, "ab") as fh:
        for job in work:
            fh.write(job[1].read_bytes())
    return cpu


def _counts(demos: Path, skills: tuple[str, ...]) -> dict[str, dict[str, int]]:
    from tasp_cli.demos.io import read_demos

    every = read_demos(demos)
    return {s: {"runs": sum(d.skill == s for d in every),
                "successes": sum(d.skill == s and d.success for d in every)}
            for s in skills}


def record(bundle: Path, demos: Path, runs: int, *, perturb: float = 0.02,
           explore: float = 0.02, skills: tuple[str, ...] = SKILLS, first_seed: int = 1000,
           jobs: int = 1, top_up: int = 0) -> dict[str, Any]:
    """At least ``runs`` demonstrations of each skill, from perturbed, exploring
    simulations of the bundle appended to ``demos``; seeds ``first_seed`` on, apart from
    the seeds the check uses.

    First ``runs`` simulations exploring every skill. A run stops at its first failed
    step, so a later skill is reached less often: up to ``top_up`` further simulations
    (seeds continuing, in rounds of as many as the reach rate so far says are missing)
    explore only the skills still short. Each run records into its own file
    and the files are joined in seed order, so ``jobs`` changes the wall time only."""
    t0 = time.perf_counter()
    cpu = _record_batch(bundle, demos, range(first_seed, first_seed + runs), perturb,
                        explore, skills, jobs)
    counts, rounds, seed = _counts(demos, skills), [], first_seed + runs
    while seed < first_seed + runs + top_up:
        short = tuple(s for s in skills if counts[s]["runs"] < runs)
        if not short:
            break
        rate = min(counts[s]["runs"] for s in short) / len(cpu)
        need = max(runs - counts[s]["runs"] for s in short)
        n = min(first_seed + runs + top_up - seed, math.ceil(need / max(rate, 0.1)))
        cpu += _record_batch(bundle, demos, range(seed, seed + n), perturb, explore, short,
                             jobs)
        rounds.append({"skills": list(short), "seeds": [seed, seed + n - 1]})
        seed += n
        counts = _counts(demos, skills)
    return {"simulations": len(cpu), "seeds": [first_seed, seed - 1], "top_up": rounds,
            "jobs": jobs, "wall_s": round(time.perf_counter() - t0, 1),
            "cpu_s": round(sum(c for c in cpu if c == c), 1), "cpu_s_per_run": _spread(cpu),
            "demonstrations": counts}


def _spread(xs: list[float]) -> dict[str, float]:
    import statistics

    xs = [x for x in xs if x == x]   # nan: not measured
    if not xs:
        return {}
    return {"runs": len(xs), "median": round(statistics.median(xs), 2), "min": round(min(xs), 2),
            "max": round(max(xs), 2)}


def learned_copy(demos: Path, folder: Path, skills: tuple[str, ...] = SKILLS,
                 problem: Path = PROBLEM) -> tuple[Path, dict[str, Any]]:
    """manifests/ and problems/ copies in ``folder``, the skills' envelopes replaced by
    learned ones; returns the problem copy and each fit's report."""
    from tasp_cli.learn.run import LearnRequest, learn_envelope

    for sub in ("manifests", "problems"):
        (folder / sub).mkdir(parents=True, exist_ok=True)
    manifest = folder / "manifests" / MANIFEST.name
    shutil.copyfile(MANIFEST, manifest)
    shutil.copyfile(problem, folder / "problems" / problem.name)
    shutil.copytree(ROOT / "robots", folder / "robots", dirs_exist_ok=True)
    reports = {}
    for s in skills:
        rep = learn_envelope(LearnRequest(demos=[demos], manifest=manifest, skill=s,
                                          out=folder / f"{s}.envelope.yaml", merge=True))
        reports[s] = rep.to_json()
    return folder / "problems" / problem.name, reports


def volumes(manifest: Path, skill: str) -> dict[str, float]:
    """Volume-like sizes of a skill's envelope: the tip ball (m3), the base box (m2 x
    rad) and the sweep boxes (m3)."""
    from tasp_cli.manifest.load import load_manifest

    env = load_manifest(manifest).model.skills[skill].envelope
    assert env is not None
    out: dict[str, float] = {}
    tip = env.initiation.tip
    if tip is not None and not isinstance(tip, list):
        out["tip_ball_m3"] = round(4 / 3 * math.pi * tip.tol.xyz ** 3, 8)
        out["tip_tol_rpy"] = tip.tol.rpy
    b = env.initiation.base
    if b is not None:
        yaw = (b.yaw[1] - b.yaw[0]) if isinstance(b.yaw, tuple) else 2 * b.yaw.tol
        out["base_m2_rad"] = round((b.x[1] - b.x[0]) * (b.y[1] - b.y[0]) * yaw, 6)
    out["sweep_m3"] = round(sum(math.prod(s.box) for s in env.sweep), 5)
    return out


def _check_one(job: tuple[Path, int, float]) -> tuple[bool, str, float]:
    bundle, seed, perturb = job
    t0 = time.process_time()
    r = simulate(bundle, seed, perturb)
    return bool(r.success), "" if r.success else r.summary(), time.process_time() - t0


def check(problem: Path, work: Path, seeds: int, perturb: float, jobs: int = 1
          ) -> dict[str, Any]:
    """Plan the problem and simulate its bundle over ``seeds`` perturbed seeds."""
    from tasp_cli.bundle.reader import read_bundle

    bundle = work / "bundle"
    if bundle.exists():
        shutil.rmtree(bundle)
    rep = plan(problem, bundle)
    steps = [s.skill for s in read_bundle(bundle).plan.steps]
    got = _pool_map(_check_one, [(bundle, seed, perturb) for seed in range(seeds)], jobs)
    fails = [{"seed": seed, "message": msg} for seed, (ok, msg, _) in enumerate(got)
             if not ok]
    return {"plan_steps": steps, "task_plans": rep.summary["statistics"]["task_plans"],
            "goal_holds": sum(ok for ok, _, _ in got), "seeds": seeds, "failures": fails,
            "cpu_s_per_run": _spread([c for _, _, c in got])}


def run(runs: int, seeds: int, work: Path, perturb: float = 0.02,
        demos: Path | None = None, jobs: int = 1, top_up: int = 0) -> dict[str, Any]:
    """The whole loop; with ``demos``, learn from that file instead of recording."""
    work.mkdir(parents=True, exist_ok=True)
    hand = check(PROBLEM, work / "hand", seeds, perturb, jobs)
    if demos is None:
        demos = work / "demos.jsonl"
        if demos.exists():
            demos.unlink()
        rec = record(work / "hand" / "bundle", demos, runs, jobs=jobs, top_up=top_up)
    else:
        rec = {"file": str(demos), "demonstrations": _counts(demos, SKILLS)}
    problem, fits = learned_copy(demos, work / "learned")
    learned = check(problem, work / "learned", seeds, perturb, jobs)
    sizes = {s: {"hand": volumes(MANIFEST, s),
                 "learned": volumes(work / "learned" / "manifests" / MANIFEST.name, s)}
             for s in SKILLS}
    return {"record": rec, "fits": fits, "sizes": sizes, "hand_written": hand,
            "learned": learned, "same_structure": hand["plan_steps"] == learned["plan_steps"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=200, help="recording simulations")
    ap.add_argument("--seeds", type=int, default=20, help="perturbed seeds of the check")
    ap.add_argument("--perturb", type=float, default=0.02)
    ap.add_argument("--work", type=Path, default=Path("learn-envelope-work"))
    ap.add_argument("--out", type=Path)
    ap.add_argument("--demos", type=Path, help="learn from this file instead of recording")
    ap.add_argument("--top-up", type=int, default=0, metavar="N",
                    help="at most N more simulations, exploring only the skills that got "
                    "fewer than --runs demonstrations")
    ap.add_argument("--jobs", type=int, default=1, help="simulations at once (processes); "
                    "the figures do not depend on it")
    ap.add_argument("--smoke", action="store_true", help="6 runs, 2 seeds")
    a = ap.parse_args()
    runs, seeds = (6, 2) if a.smoke else (a.runs, a.seeds)
    result = run(runs, seeds, a.work, a.perturb, a.demos, a.jobs, a.top_up)
    for s, fit in result["fits"].items():
        print(f"{s}: {fit['demonstrations']} demonstrations; training {fit['training']}; "
              f"held out {fit['held_out']}")
        print(f"  sizes hand-written {result['sizes'][s]['hand']}, learned "
              f"{result['sizes'][s]['learned']}")
    for k in ("hand_written", "learned"):
        r = result[k]
        print(f"{k}: {len(r['plan_steps'])} steps, goal holds in {r['goal_holds']}/{r['seeds']}")
    print(f"same structure: {result['same_structure']}")
    if a.out:
        a.out.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
