"""The ``learned_policy`` skill class, and its shipped example CloseDoor.

CloseDoor is a behaviour-cloned multilayer perceptron (numpy only) that pushes an open
hinged door shut with the robot's tool tip, closed loop, from observations. It is trained
by ``scripts/train_close_door.py`` (outside the package: nothing runs it at runtime) on
scripted demonstrations in the door's articulated ``sim_model``
(:mod:`tasp_cli.skills.door_sim`); the weights ship in
``tasp_cli/skills/data/close_door.npz`` with their training record in ``close_door.json``.

Why a tip-space policy: the planner treats the skill as a black box whose envelope is
given relative to the door, so the policy sees and commands only door-relative, planar
quantities. It is robot-agnostic; the executor turns the tip velocity it asks for into
arm motion (IK), and the same weights run on a stand-in pusher in training and tests.

Everything is in the door's hinge frame (origin on the hinge axis, z up), planar:

- observation ``[theta, omega, tip_x, tip_y, cp_x, cp_y]``: the ``sim_model`` joint
  value and rate, the tool tip, and the contact point on the slab's push face (the face
  that trails when the door closes: room B's side for ``d1``) near the free end at the
  current angle (:func:`close_door_observation`);
- action ``[vx, vy]``: a tip velocity command, m/s, clipped to ``max_speed``.

The skill starts at the ``open`` model's handle frame, which is on the face that *leads*
when the door closes (room A's side): pushing there only opens the door further. So the
policy first takes the tip along the slab, round its free end onto the push face, and
then pushes along the closing arc, slowing near the stop. An arm must do the same.

Runtime API (what ``tasp simulate`` calls)::

    policy = MLPPolicy.load(resolve_weights("close_door.npz"))
    ok, info = run_close_door(env, policy, max_steps=400, rng=rng)  # env: DoorEnvLike
    outcome = close_door(ctx)      # the manifest's sim: (ctx: skills.protocol.SkillContext)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tasp_cli.skills.protocol import Policy, SkillContext, SkillOutcome, model_change

Array = NDArray[np.float64]

#: Success: the joint within this of the ``closed`` state value, rad ...
CLOSED_TOL = 0.05
#: ... and at rest, rad/s ...
REST_TOL = 0.05
#: ... for this many consecutive control steps (so a door bouncing off its stop fails).
SETTLE_STEPS = 5


@dataclass(frozen=True)
class DoorGeometry:
    """What the policy needs to know about a door: the slab's size and where it points.

    ``axis_angle`` is the slab's direction (hinge to free end) at joint value 0, in the
    hinge frame; ``closed`` and ``open`` are the ``sim_model`` joint values of the two
    static models. The push face is the one that trails when the door turns from
    ``open`` to ``closed``; ``push_offset`` puts the contact point that far in from the
    free end (the most leverage that keeps the tool clear of the frame when shut).
    """

    length: float
    half_thickness: float
    axis_angle: float
    closed: float
    open: float
    tip_radius: float = 0.02
    push_offset: float = 0.06

    @property
    def closing_sign(self) -> float:
        return 1.0 if self.closed >= self.open else -1.0

    def axes(self, theta: float) -> tuple[Array, Array]:
        """(e_u along the slab to its free end, e_n out of the push face), hinge frame."""
        a = self.axis_angle + theta
        e_u = np.array([math.cos(a), math.sin(a)])
        # closing moves slab points along s * (z x e_u); the push face looks the other way
        e_n = -self.closing_sign * np.array([-e_u[1], e_u[0]])
        return e_u, e_n

    def to_slab(self, theta: float, xy: ArrayLike) -> tuple[float, float]:
        """A hinge-frame point as (u along the slab, n off its mid-plane, + on the push side)."""
        e_u, e_n = self.axes(theta)
        p = np.asarray(xy, dtype=float)[:2]
        return float(p @ e_u), float(p @ e_n)

    def from_slab(self, theta: float, u: float, n: float) -> Array:
        e_u, e_n = self.axes(theta)
        return u * e_u + n * e_n

    def contact_point(self, theta: float) -> Array:
        """The point on the push face ``push_offset`` in from the free end."""
        return self.from_slab(theta, self.length - self.push_offset, self.half_thickness)

    def closing_error(self, theta: float) -> float:
        """How far the door still has to turn to be closed, rad (negative: past it)."""
        return self.closing_sign * (self.closed - theta)


def close_door_observation(theta: float, omega: float, tip_xy: ArrayLike,
                           geometry: DoorGeometry) -> Array:
    """The policy's input: ``[theta, omega, tip_x, tip_y, cp_x, cp_y]`` (hinge frame).

    ``cp`` is :meth:`DoorGeometry.contact_point`: redundant with ``theta`` in principle,
    but it hands the network the push face's position and direction linearly, so a small
    MLP need not learn the trigonometry.
    """
    tip = np.asarray(tip_xy, dtype=float)[:2]
    cp = geometry.contact_point(theta)
    return np.array([theta, omega, tip[0], tip[1], cp[0], cp[1]])


def clip_speed(v: ArrayLike, max_speed: float) -> Array:
    """Scale a velocity down (never up) to at most ``max_speed``, keeping its direction."""
    out = np.asarray(v, dtype=float).copy()
    speed = float(np.linalg.norm(out))
    if speed > max_speed:
        out *= max_speed / speed
    return out


@dataclass
class MLPPolicy:
    """A tanh MLP with input and output standardisation: observation -> tip velocity.

    ``layers`` are (W, b) pairs, W of shape (in, out); hidden layers use tanh, the last
    is linear. Inputs are standardised with ``x_mean``/``x_std`` and outputs mapped back
    with ``y_mean``/``y_std``, so the stored weights are scale-free. Numpy only, so the
    policy runs wherever tasp runs; float64 arithmetic, so a given file and observation
    always give the same action.
    """

    layers: list[tuple[Array, Array]]
    x_mean: Array
    x_std: Array
    y_mean: Array
    y_std: Array
    max_speed: float = 0.3
    meta: dict[str, Any] = field(default_factory=dict)

    def forward(self, x: ArrayLike) -> Array:
        """Raw network output for a batch (N, obs_dim) or one observation, unclipped."""
        h = (np.asarray(x, dtype=float) - self.x_mean) / self.x_std
        for i, (w, b) in enumerate(self.layers):
            h = h @ w + b
            if i < len(self.layers) - 1:
                h = np.tanh(h)
        return h * self.y_std + self.y_mean

    def act(self, obs: ArrayLike) -> Array:
        """The tip velocity command for one observation, clipped to ``max_speed``."""
        return clip_speed(self.forward(np.asarray(obs, dtype=float).reshape(1, -1))[0],
                          self.max_speed)

    def save(self, path: str | Path) -> None:
        """Write a compressed .npz (float32 weights: a few KB)."""
        arrays: dict[str, Any] = {
            "x_mean": self.x_mean, "x_std": self.x_std, "y_mean": self.y_mean,
            "y_std": self.y_std, "max_speed": np.array(self.max_speed),
        }
        for i, (w, b) in enumerate(self.layers):
            arrays[f"w{i}"] = w.astype(np.float32)
            arrays[f"b{i}"] = b.astype(np.float32)
        with open(path, "wb") as f:
            np.savez_compressed(f, **arrays)

    @classmethod
    def load(cls, path: str | Path) -> MLPPolicy:
        with np.load(path) as data:
            n = sum(1 for k in data.files if k.startswith("w"))
            layers = [(data[f"w{i}"].astype(float), data[f"b{i}"].astype(float))
                      for i in range(n)]
            return cls(layers, data["x_mean"].astype(float), data["x_std"].astype(float),
                       data["y_mean"].astype(float), data["y_std"].astype(float),
                       float(data["max_speed"]))

    def rounded(self) -> MLPPolicy:
        """This policy with its weights rounded as :meth:`save` stores them."""
        layers = [(w.astype(np.float32).astype(float), b.astype(np.float32).astype(float))
                  for w, b in self.layers]
        return MLPPolicy(layers, self.x_mean, self.x_std, self.y_mean, self.y_std,
                         self.max_speed, dict(self.meta))


class DoorEnvLike(Protocol):
    """What :func:`run_close_door` needs from a door world (hinge frame, planar).

    :class:`tasp_cli.skills.door_sim.DoorEnv` implements it with a stand-in pusher; an
    executor driving a whole robot implements ``set_tip_velocity`` with arm IK.
    """

    geometry: DoorGeometry

    def door_state(self) -> tuple[float, float]:
        """(joint value, joint rate) of the door's ``sim_model`` joint."""
        ...

    def tip_position(self) -> Array:
        """The tool tip (x, y) in the hinge frame."""
        ...

    def set_tip_velocity(self, v: Array) -> None:
        """Command the tip's planar velocity (m/s, hinge frame) until the next call."""
        ...

    def step(self, dt: float) -> None:
        """Advance the physics by ``dt`` seconds."""
        ...


def run_close_door(env: DoorEnvLike, policy: Policy, max_steps: int,
                   rng: np.random.Generator | None = None, *, dt: float = 0.05,
                   obs_noise: float = 0.0) -> tuple[bool, dict[str, Any]]:
    """Run the policy closed loop at ``1/dt`` Hz until the door is shut or time is up.

    Succeeds when the door is within :data:`CLOSED_TOL` of ``closed`` and at rest
    (:data:`REST_TOL`) for :data:`SETTLE_STEPS` consecutive steps; this is the skill's
    termination condition, checked on the articulated model. ``rng`` draws Gaussian
    sensing noise of std ``obs_noise`` (added to the door angle, rad, and the tip, m)
    for robustness studies; with ``obs_noise=0`` it is unused and the run is deterministic.

    ``policy`` is anything with ``act(obs)``: the MLP, or the scripted expert in training.
    ``info`` carries the trajectory the executor replays or inspects: ``tip`` (steps+1, 2),
    ``theta``/``omega`` (steps+1,), ``action`` (steps, 2), plus ``steps`` and ``reason``.
    """
    g = env.geometry
    tips, thetas, omegas, actions = [], [], [], []
    settled = 0
    ok = False
    for _ in range(max_steps + 1):
        theta, omega = env.door_state()
        tip = env.tip_position()
        tips.append(tip)
        thetas.append(theta)
        omegas.append(omega)
        if abs(theta - g.closed) < CLOSED_TOL and abs(omega) < REST_TOL:
            settled += 1
            if settled >= SETTLE_STEPS:
                ok = True
                break
        else:
            settled = 0
        if len(actions) == max_steps:
            break
        if obs_noise > 0.0:
            if rng is None:
                raise ValueError("obs_noise needs an rng")
            theta = theta + float(rng.normal(0.0, obs_noise))
            tip = tip + rng.normal(0.0, obs_noise, size=2)
        v = policy.act(close_door_observation(theta, omega, tip, g))
        actions.append(v)
        env.set_tip_velocity(v)
        env.step(dt)
    env.set_tip_velocity(np.zeros(2))
    info: dict[str, Any] = {
        "steps": len(actions), "reason": "closed" if ok else "max_steps",
        "final_theta": thetas[-1], "final_omega": omegas[-1],
        "tip": np.array(tips), "theta": np.array(thetas), "omega": np.array(omegas),
        "action": np.array(actions).reshape(-1, 2),
    }
    return ok, info


def resolve_weights(name: str | Path) -> Path:
    """A weights file: a path (absolute, or with a folder) as given; a bare file name
    from those shipped in ``tasp_cli/skills/data/``.

    Why importlib.resources: the manifest names ``close_door.npz`` without a path, and
    the file must be found the same way in a source checkout and in an installed wheel.
    A bare name is never looked up in the working directory, so a stray file there
    cannot replace the shipped weights.
    """
    path = Path(name)
    if path.is_absolute() or len(path.parts) > 1:
        if not path.is_file():
            raise FileNotFoundError(f"no weights file {path}")
        return path
    shipped = resources.files("tasp_cli.skills").joinpath("data", str(name))
    if not shipped.is_file():
        raise FileNotFoundError(f"no weights file {name!s}: not a path, and not shipped in "
                                "tasp_cli/skills/data/")
    return Path(str(shipped))


def close_door(ctx: SkillContext) -> SkillOutcome:
    """The manifest's ``sim:`` entry point for CloseDoor (``learned_policy`` class).

    Uses of the :class:`~tasp_cli.skills.protocol.SkillContext`: ``changes`` (the
    skill's one model change names the door, its open model (``from``) and its closed
    one (``to``)),
    ``params`` (``weights``: a file name, looked up relative to the manifest through
    ``resolve_file`` first, then among the shipped ones; ``max_steps``; optional ``dt``
    in s, default 0.05), ``rng``, and ``door_env(door, closed=, open_=)``: a
    :class:`DoorEnvLike` that drives this robot's tip, already in the start state (the
    door where it is, the tip where the head motion left it). The outcome's data are
    JSON-safe scalars.
    """
    try:
        change = model_change(ctx, ctx.skill)
    except ValueError as exc:
        return SkillOutcome.failure(str(exc))
    door = change["object"]
    params = dict(ctx.params or {})
    policy = MLPPolicy.load(_weights(ctx, str(params.get("weights", "close_door.npz"))))
    env = ctx.door_env(door, closed=change["to"], open_=change["from"])
    ok, info = run_close_door(env, policy, int(params.get("max_steps", 400)), ctx.rng,
                              dt=float(params.get("dt", 0.05)))
    theta = float(info["final_theta"])
    data = {"steps": info["steps"], "reason": info["reason"], "final_joint": theta,
            "final_rate": float(info["final_omega"]), "closed_value": env.geometry.closed}
    if ok:
        return SkillOutcome.success(f"{door} closed (joint {theta:.3f}) after "
                                    f"{info['steps']} steps", **data)
    return SkillOutcome.failure(f"{door} not closed after {info['steps']} steps (joint "
                                f"{theta:.3f}, closed is {env.geometry.closed:.3f})", **data)


def _weights(ctx: SkillContext, name: str) -> Path:
    """The user's file next to the manifest if there is one, else tasp's shipped one."""
    try:
        own = Path(ctx.resolve_file(name))
    except (OSError, LookupError, ValueError):
        own = None
    if own is not None and own.is_file():
        return own
    return resolve_weights(name)
