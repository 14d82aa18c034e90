"""CloseDoor, the shipped learned policy, run closed loop on the door's real sim_model.

Everything here uses real PyBullet (DIRECT) and the shipped weights; the starting
states are the shipped ones: ``sample_start(env, default_rng(seed))`` for seeds 0-9,
which training never draws from (its streams are ``default_rng([seed, tag, i])``).
"""

from __future__ import annotations

import importlib.util
import json
import sys
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType, SimpleNamespace

import numpy as np
import pytest

from tasp_cli.manifest.load import LoadedProblem, load_problem
from tasp_cli.skills.door_sim import DoorEnv, DoorSpec, door_geometry, sample_start
from tasp_cli.skills.learned_policy import (
    CLOSED_TOL,
    MLPPolicy,
    close_door,
    resolve_weights,
    run_close_door,
)
from tasp_cli.skills.protocol import Status
from tasp_cli.world._pb import p

ROOT = Path(__file__).resolve().parents[2]
SPOT = ROOT / "problems" / "spot_erase_board.yaml"


def _training_script() -> ModuleType:
    """scripts/train_close_door.py (outside the runtime package), loaded as a module."""
    path = ROOT / "scripts" / "train_close_door.py"
    spec = importlib.util.spec_from_file_location("train_close_door", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module   # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


training = _training_script()
MAX_STEPS = 400  # manifests/spot.yaml, CloseDoor params


@pytest.fixture(scope="module")
def lp() -> LoadedProblem:
    return load_problem(SPOT)


@pytest.fixture(scope="module")
def spec(lp: LoadedProblem) -> DoorSpec:
    return DoorSpec.from_problem(lp, "d1", closed="closed", open_="open", frame="handle")


@pytest.fixture(scope="module")
def env(spec: DoorSpec) -> Iterator[DoorEnv]:
    with DoorEnv(spec) as e:
        yield e


@pytest.fixture(scope="module")
def policy() -> MLPPolicy:
    return MLPPolicy.load(resolve_weights("close_door.npz"))


def test_shipped_weights_load(policy: MLPPolicy) -> None:
    path = resolve_weights("close_door.npz")
    assert path.parent.name == "data" and path.stat().st_size < 16_000
    assert [w.shape for w, _ in policy.layers] == [(6, 32), (32, 32), (32, 2)]
    v = policy.act(np.zeros(6))
    assert v.shape == (2,) and np.linalg.norm(v) <= policy.max_speed + 1e-12
    meta = json.loads(path.with_suffix(".json").read_text())
    assert meta["dataset_pairs"] > 0 and meta["eval"]["policy"]["rate"] >= 0.9


def test_manifest_names_the_shipped_weights(lp: LoadedProblem) -> None:
    impl = lp.manifest.model.skills["CloseDoor"].implementation
    assert impl.class_ == "learned_policy"
    assert impl.sim == "tasp_cli.skills.learned_policy:close_door"
    assert resolve_weights(impl.params["weights"]).is_file()


def test_policy_closes_the_door_from_shipped_starts(env: DoorEnv, policy: MLPPolicy,
                                                    lp: LoadedProblem) -> None:
    closed = lp.model.objects["d1"].sim_model.states["closed"]
    wins = 0
    for seed in range(10):
        env.reset(*sample_start(env, np.random.default_rng(seed)))
        ok, info = run_close_door(env, policy, MAX_STEPS)
        assert not env.obstacle_contacts, f"seed {seed}: the tool touched {env.obstacle_contacts}"
        if ok:
            wins += 1
            assert abs(info["final_theta"] - closed) < CLOSED_TOL
            assert info["steps"] <= MAX_STEPS
    assert wins >= 9, f"closed the door in {wins} of 10 trials"


def test_policy_also_closes_from_the_push_face(env: DoorEnv, policy: MLPPolicy) -> None:
    """If the initiation pose moves to the push face, the same weights still work."""
    wins = 0
    for seed in range(5):
        env.reset(*sample_start(env, np.random.default_rng(seed), side="push"))
        wins += run_close_door(env, policy, MAX_STEPS)[0]
    assert wins >= 4


def test_the_door_is_moved_by_contact_only(env: DoorEnv) -> None:
    """With the tool held still away from the slab, the door stays where it was."""
    env.reset(env.geometry.open + 0.02, [1.5, 1.0])
    env.step(2.0)
    theta, omega = env.door_state()
    assert theta == pytest.approx(env.geometry.open + 0.02, abs=1e-4) and abs(omega) < 1e-3


@pytest.mark.parametrize("model", ["closed", "open"])
def test_sim_model_states_match_the_static_models(env: DoorEnv, lp: LoadedProblem,
                                                  model: str) -> None:
    """At ``states[model]`` the URDF's slab fills the static model's box (world AABB)."""
    obj = lp.model.objects["d1"]
    value = obj.sim_model.states[model]
    (box,) = obj.models[model].shapes
    hinge = np.array(obj.pose.xyz)
    lo = hinge + np.array(box.xyz) - 0.5 * np.array(box.box)
    hi = hinge + np.array(box.xyz) + 0.5 * np.array(box.box)
    env.reset(value, [1.5, 1.0])
    got_lo, got_hi = (np.array(v) for v in p.getAABB(env.door, env.joint,
                                                      physicsClientId=env.client))
    np.testing.assert_allclose(got_lo, lo, atol=1e-3)
    np.testing.assert_allclose(got_hi, hi, atol=1e-3)
    assert getattr(env.geometry, model) == value


def test_geometry_helper_agrees_with_the_env(env: DoorEnv, spec: DoorSpec) -> None:
    assert door_geometry(spec) == env.geometry
    g = env.geometry
    assert (g.length, g.half_thickness) == pytest.approx((0.9, 0.02))
    u, n = g.to_slab(g.open, spec.handle)  # the handle is on the face that leads
    assert (u, n) == pytest.approx((0.8, -0.06), abs=1e-4)


def test_same_seed_same_trajectory(spec: DoorSpec, env: DoorEnv, policy: MLPPolicy) -> None:
    """The module's env (after other episodes) and a fresh one give the same episode."""
    runs = []
    with DoorEnv(spec) as fresh:
        for e in (env, fresh):
            e.reset(*sample_start(e, np.random.default_rng(3)))
            runs.append(run_close_door(e, policy, MAX_STEPS)[1])
    np.testing.assert_array_equal(runs[0]["tip"], runs[1]["tip"])
    np.testing.assert_array_equal(runs[0]["theta"], runs[1]["theta"])


def test_entry_point_with_a_skill_context(env: DoorEnv) -> None:
    env.reset(*sample_start(env, np.random.default_rng(7)))

    def resolve_file(rel: str) -> Path:
        raise FileNotFoundError(rel)

    asked: list[tuple[str, str, str]] = []

    def door_env(name: str, *, closed: str, open_: str) -> DoorEnv:
        asked.append((name, closed, open_))
        return env

    # the door and its models come from the skill's model change, not from names
    ctx = SimpleNamespace(skill="CloseDoor", args={"portal": "d1", "at": "p_d1_b"},
                          changes=[{"kind": "model", "object": "d1", "from": "open",
                                    "to": "closed"}],
                          params={"weights": "close_door.npz", "max_steps": MAX_STEPS},
                          rng=np.random.default_rng(0), resolve_file=resolve_file,
                          door_env=door_env)
    outcome = close_door(ctx)
    assert outcome.status is Status.SUCCESS, outcome.message
    assert json.dumps(outcome.data)  # JSON-safe for the executor's report
    assert abs(outcome.data["final_joint"] - outcome.data["closed_value"]) < CLOSED_TOL
    assert asked == [("d1", "closed", "open")]


def test_training_runs_end_to_end_on_a_tiny_budget(tmp_path: Path) -> None:
    out = tmp_path / "close_door.npz"
    argv = ["--out", str(out), "--demos", "3", "--rounds", "1", "--rollouts", "2",
            "--epochs", "2", "--final-epochs", "2", "--eval-seeds", "0"]
    assert training.main(argv) == 0
    policy = MLPPolicy.load(out)
    assert policy.act(np.zeros(6)).shape == (2,)
    meta = json.loads(out.with_suffix(".json").read_text())
    assert meta["dataset_pairs"] > 0 and meta["seed"] == 0
