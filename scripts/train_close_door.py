"""Train CloseDoor: scripted demonstrations, behaviour cloning (with DAgger), evaluation.

Run from the repository (it reads the problem for the door, its walls and its handle)::

    python scripts/train_close_door.py --out tasp_cli/skills/data/close_door.npz

and it writes the weights plus ``close_door.json`` (seed, dataset size, losses, success
rates) next to them. The same seed gives the same files: every random draw comes from a
``numpy.random.Generator`` seeded from ``--seed``, and the simulation is rebuilt for
every episode.

The expert is a scripted tip controller in the slab's frame (u along the slab, n off
its mid-plane, + on the push face). From the handle, which is on the face that leads
when the door closes, it goes along the slab past the free end, comes round onto the
push face, then pushes ``push_offset`` in from the free end along the closing arc,
slowing as the door nears ``closed`` so it does not bounce off its stop.

Why DAgger on top of plain cloning: the expert switches mode at the slab's end, and a
cloned policy that cuts that corner reaches states the expert never visits. Each round
rolls out the current policy, labels every state it visits with the expert's action,
and retrains on everything collected so far. The first round adds noise to the expert's
executed actions (labels stay clean) so the data already covers small deviations.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tasp_cli.skills.door_sim import DoorEnv, DoorSpec, sample_start
from tasp_cli.skills.learned_policy import (
    Array,
    DoorGeometry,
    MLPPolicy,
    clip_speed,
    close_door_observation,
    run_close_door,
)

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "spot_erase_board.yaml"
CRUISE = 0.25  # m/s, the expert's travel speed (policy clip: 0.3)
GAIN = 4.0  # 1/s, position gain towards a waypoint
STOP = 0.01  # rad: closer than this to closed, the expert stops


def expert_action(obs: Array, g: DoorGeometry) -> Array:
    """The scripted expert's tip velocity (hinge frame) for one observation."""
    theta, tip = float(obs[0]), obs[2:4]  # the expert ignores the rate: it servos position
    err = g.closing_error(theta)
    if err < STOP:
        return np.zeros(2)
    u, n = g.to_slab(theta, tip)
    touch = g.half_thickness + g.tip_radius  # n of the tool's centre on the push face
    u_push = g.length - g.push_offset
    u_clear = g.length + g.tip_radius + 0.03  # past the free end with room to turn
    e_u, e_n = g.axes(theta)
    if n < 0.0 and u < u_clear - 0.005:  # behind the slab: go past its end
        target = (u_clear + 0.03, -(touch + 0.02))
    elif n < touch + 0.01 and u >= u_clear - 0.005:  # past the end: come round
        target = (u_clear, touch + 0.03)
    elif u > g.length - 0.02:  # on the push side, but not over the face yet
        target = (u_push, max(n, touch + 0.02))
    else:  # push along the closing arc, keeping contact, slower near closed
        rate = float(np.clip(1.0 * err, 0.08, 0.3))
        v_u = GAIN * (u_push - u)
        v_n = -rate * u - GAIN * (n - touch + 0.003)
        return clip_speed(v_u * e_u + v_n * e_n, 0.3)
    v = GAIN * ((target[0] - u) * e_u + (target[1] - n) * e_n)
    return clip_speed(v, CRUISE)


@dataclass
class Expert:
    """The expert as a policy (``act``), optionally with Gaussian action noise (DART)."""

    geometry: DoorGeometry
    noise: float = 0.0
    rng: np.random.Generator | None = None

    def act(self, obs: Array) -> Array:
        v = expert_action(obs, self.geometry)
        if self.noise > 0.0 and self.rng is not None:
            v = v + self.rng.normal(0.0, self.noise, size=2)
        return clip_speed(v, 0.3)


@dataclass
class Mixture:
    """DAgger's roll-out policy: the expert with probability ``beta`` per step."""

    expert: Expert
    learner: MLPPolicy
    beta: float
    rng: np.random.Generator

    def act(self, obs: Array) -> Array:
        if self.rng.random() < self.beta:
            return self.expert.act(obs)
        return self.learner.act(obs)


def collect(env: DoorEnv, policy: Any, starts: Sequence[tuple[float, Array]],
            max_steps: int) -> tuple[Array, Array, int]:
    """Roll ``policy`` out from each start; label every visited state with the expert."""
    g = env.geometry
    xs, ys, wins = [], [], 0
    for theta, tip in starts:
        env.reset(theta, tip)
        ok, info = run_close_door(env, policy, max_steps)
        wins += ok
        for k in range(info["steps"]):
            obs = close_door_observation(info["theta"][k], info["omega"][k], info["tip"][k], g)
            xs.append(obs)
            ys.append(expert_action(obs, g))
    return np.array(xs), np.array(ys), wins


def starts_for(env: DoorEnv, seed: int, tag: int, n: int,
               push_share: float) -> list[tuple[float, Array]]:
    """``n`` training start states; streams ``[seed, tag, i]`` never meet the test seeds."""
    out = []
    for i in range(n):
        rng = np.random.default_rng([seed, tag, i])
        side = "push" if rng.random() < push_share else "handle"
        out.append(sample_start(env, rng, side=side))
    return out


def init_mlp(rng: np.random.Generator, sizes: Sequence[int]) -> list[tuple[Array, Array]]:
    """Glorot-uniform weights, zero biases."""
    layers = []
    for a, b in itertools.pairwise(sizes):
        lim = np.sqrt(6.0 / (a + b))
        layers.append((rng.uniform(-lim, lim, size=(a, b)), np.zeros(b)))
    return layers


def fit(policy: MLPPolicy, x: Array, y: Array, rng: np.random.Generator, epochs: int,
        batch: int = 256, lr: float = 3e-3) -> list[float]:
    """Minibatch Adam on mean squared error in standardised units; returns epoch losses.

    The learning rate decays by cosine to a tenth over the run; the policy's layers are
    updated in place, and its normalisation is fixed beforehand from the data. Float32
    throughout: the weights are stored so anyway, and numpy's tanh is several times
    faster in single precision.
    """
    f32 = np.float32
    xn = ((x - policy.x_mean) / policy.x_std).astype(f32)
    yn = ((y - policy.y_mean) / policy.y_std).astype(f32)
    policy.layers = [(w.astype(f32), b.astype(f32)) for w, b in policy.layers]
    params = [a for wb in policy.layers for a in wb]
    m = [np.zeros_like(a) for a in params]
    v = [np.zeros_like(a) for a in params]
    b1, b2, t = 0.9, 0.999, 0
    steps = epochs * max(1, -(-len(x) // batch))
    losses = []
    for _ in range(epochs):
        order = rng.permutation(len(x))
        total = 0.0
        for s in range(0, len(x), batch):
            idx = order[s:s + batch]
            loss, grads = _loss_and_grads(policy.layers, xn[idx], yn[idx])
            total += loss * len(idx)
            t += 1
            rate = lr * (0.1 + 0.9 * 0.5 * (1 + np.cos(np.pi * min(1.0, t / steps))))
            for k, gk in enumerate(grads):
                m[k] = b1 * m[k] + (1 - b1) * gk
                v[k] = b2 * v[k] + (1 - b2) * gk * gk
                params[k] -= f32(rate) * (m[k] / (1 - b1**t)) / (np.sqrt(v[k] / (1 - b2**t)) + 1e-8)
        losses.append(total / len(x))
    return losses


def _loss_and_grads(layers: list[tuple[Array, Array]], x: Array,
                    y: Array) -> tuple[float, list[Array]]:
    """MSE and its gradients by backpropagation through tanh hidden layers."""
    acts = [x]
    h = x
    for i, (w, b) in enumerate(layers):
        h = h @ w + b
        if i < len(layers) - 1:
            h = np.tanh(h)
        acts.append(h)
    diff = acts[-1] - y
    loss = float(np.mean(np.sum(diff * diff, axis=1)))
    delta = 2.0 * diff / len(x)
    grads: list[Array] = []
    for i in range(len(layers) - 1, -1, -1):
        w, _ = layers[i]
        grads[:0] = [acts[i].T @ delta, delta.sum(axis=0)]
        if i > 0:
            delta = (delta @ w.T) * (1.0 - acts[i] ** 2)
    return loss, grads


def evaluate(env: DoorEnv, policy: Any, seeds: Sequence[int], max_steps: int,
             side: str = "handle") -> dict[str, Any]:
    """Closed-loop success over start states ``default_rng(seed)`` (the tests' seeds)."""
    wins, steps, touched = 0, [], 0
    for seed in seeds:
        env.reset(*sample_start(env, np.random.default_rng(seed), side=side))
        ok, info = run_close_door(env, policy, max_steps)
        wins += ok
        touched += bool(env.obstacle_contacts)
        if ok:
            steps.append(info["steps"])
    return {"seeds": [int(seeds[0]), int(seeds[-1])], "n": len(seeds), "successes": wins,
            "rate": wins / len(seeds), "wall_touches": touched,
            "mean_steps": float(np.mean(steps)) if steps else None}


def train(spec: DoorSpec, *, seed: int = 0, demos: int = 50, rounds: int = 3,
          rollouts: int = 30, epochs: int = 25, final_epochs: int = 60, hidden: int = 32,
          max_steps: int = 400, eval_seeds: int = 100, dart_noise: float = 0.08,
          push_share: float = 0.25, log: Any = None) -> tuple[MLPPolicy, dict[str, Any]]:
    """The whole recipe; returns the policy (weights as stored) and its training record."""
    t0 = time.perf_counter()
    say = log or (lambda msg: None)
    with DoorEnv(spec) as env:
        g = env.geometry
        rng = np.random.default_rng([seed, 0])
        expert = Expert(g, dart_noise, np.random.default_rng([seed, 1]))
        x, y, wins = collect(env, expert, starts_for(env, seed, 10, demos, push_share),
                             max_steps)
        say(f"demos: {demos} episodes, {len(x)} pairs, noisy expert closed {wins}")
        policy = MLPPolicy(init_mlp(rng, [x.shape[1], hidden, hidden, 2]), x.mean(0),
                           x.std(0) + 1e-6, y.mean(0), y.std(0) + 1e-6)
        losses = fit(policy, x, y, rng, epochs)
        history = [{"round": 0, "pairs": len(x), "loss": losses[-1], "rollout_wins": wins}]
        for r in range(1, rounds + 1):
            beta = 0.5 if r == 1 else 0.0
            mix = Mixture(Expert(g), policy, beta, np.random.default_rng([seed, 2, r]))
            xr, yr, wins = collect(env, mix, starts_for(env, seed, 10 + r, rollouts,
                                                        push_share), max_steps)
            x, y = np.concatenate([x, xr]), np.concatenate([y, yr])
            losses = fit(policy, x, y, rng, final_epochs if r == rounds else epochs)
            history.append({"round": r, "beta": beta, "pairs": len(x), "loss": losses[-1],
                            "rollout_wins": wins, "rollouts": rollouts})
            say(f"dagger round {r}: beta {beta}, {wins}/{rollouts} closed, {len(x)} pairs, "
                f"loss {losses[-1]:.4f}")
        policy = policy.rounded()
        train_s = time.perf_counter() - t0
        seeds = list(range(eval_seeds))
        results = {
            "expert": evaluate(env, Expert(g), seeds, max_steps),
            "policy": evaluate(env, policy, seeds, max_steps),
            "policy_push_side": evaluate(env, policy, seeds, max_steps, side="push"),
        } if eval_seeds else {}
        for k, res in results.items():
            say(f"eval {k}: {res['successes']}/{res['n']} closed, mean steps "
                f"{res['mean_steps']}")
    final_loss = float(np.mean(np.sum(((policy.forward(x) - y) / policy.y_std) ** 2, axis=1)))
    meta = {
        "skill": "CloseDoor", "seed": seed, "observation": "theta, omega, tip_x, tip_y, "
        "cp_x, cp_y (hinge frame)", "action": "tip vx, vy (m/s, hinge frame)",
        "architecture": [int(x.shape[1]), hidden, hidden, 2], "activation": "tanh",
        "max_speed": policy.max_speed, "dataset_pairs": len(x), "demo_episodes": demos,
        "dagger_rounds": rounds, "rollouts_per_round": rollouts, "dart_noise": dart_noise,
        "final_loss_stored_weights": final_loss, "history": history,
        "train_seconds": round(train_s, 1), "eval": results,
        "geometry": {"length": g.length, "half_thickness": g.half_thickness,
                     "tip_radius": g.tip_radius, "push_offset": g.push_offset,
                     "closed": g.closed, "open": g.open},
    }
    policy.meta = meta
    return policy, meta


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True, help="weights file (.npz)")
    ap.add_argument("--problem", type=Path, default=PROBLEM)
    ap.add_argument("--door", default="d1")
    ap.add_argument("--open-model", default="open",
                    help="the door's static model CloseDoor starts in")
    ap.add_argument("--closed-model", default="closed",
                    help="the door's static model CloseDoor ends in")
    ap.add_argument("--frame", default="handle",
                    help="the open model's frame the tool starts at")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--demos", type=int, default=50)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--rollouts", type=int, default=30)
    ap.add_argument("--epochs", type=int, default=25)
    ap.add_argument("--final-epochs", type=int, default=60)
    ap.add_argument("--eval-seeds", type=int, default=100)
    args = ap.parse_args(argv)
    from tasp_cli.manifest.load import load_problem

    spec = DoorSpec.from_problem(load_problem(args.problem), args.door,
                                 closed=args.closed_model, open_=args.open_model,
                                 frame=args.frame)
    policy, meta = train(spec, seed=args.seed, demos=args.demos, rounds=args.rounds,
                         rollouts=args.rollouts, epochs=args.epochs,
                         final_epochs=args.final_epochs, eval_seeds=args.eval_seeds,
                         log=lambda msg: print(msg, file=sys.stderr))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    policy.save(args.out)
    args.out.with_suffix(".json").write_text(json.dumps(meta, indent=1) + "\n")
    print(f"wrote {args.out} ({args.out.stat().st_size} bytes) and "
          f"{args.out.with_suffix('.json').name}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
