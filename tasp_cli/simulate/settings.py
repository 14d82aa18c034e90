"""What one ``tasp simulate`` run is asked to do, as a frozen request.

Why a request object: the command stays thin (options -> SimulateRequest -> simulate),
and tests and the benchmark call exactly what the CLI calls.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Perturbation:
    """Execution-time uncertainty (docs/execution.md): object poses displaced before the
    run by N(0, ``sigma``) in x and y and N(0, ``yaw_sigma``) in yaw, and every observed
    pose off the truth by N(0, ``obs_sigma``) (and ``obs_yaw_sigma``)."""

    sigma: float = 0.0
    yaw_sigma: float = 0.0
    obs_sigma: float = 0.0
    obs_yaw_sigma: float = 0.0

    @classmethod
    def from_sigma(cls, sigma: float, obs_sigma: float | None = None) -> Perturbation:
        """The defaults tied to one figure: yaw sigma/0.4 rad per m (0.05 rad at 2 cm),
        observations a quarter of the displacement."""
        obs = sigma / 4.0 if obs_sigma is None else obs_sigma
        return cls(sigma, sigma / 0.4, obs, obs / 0.4)

    @property
    def active(self) -> bool:
        return any(v > 0 for v in (self.sigma, self.yaw_sigma, self.obs_sigma,
                                   self.obs_yaw_sigma))


@dataclass(frozen=True)
class SimulateRequest:
    bundle: Path
    seed: int = 0
    perturbation: Perturbation = Perturbation()
    trust: bool = False
    record: Path | None = None
    record_size: tuple[int, int] = (640, 480)
    #: append a demonstration of every executed skill to this file (.jsonl or .parquet)
    record_demos: Path | None = None
    #: offset every tip target and base goal by N(0, explore) m (simulate/explore.py)
    explore: float = 0.0
    #: the skills whose initiations are explored (empty: every skill)
    explore_skills: frozenset[str] = frozenset()
    #: verify the bundle's hashes (off only for tests of the checks themselves)
    verify: bool = True
