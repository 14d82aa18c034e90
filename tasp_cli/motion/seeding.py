"""OMPL's global random state, tamed: imported lazily, quiet, and seeded per query.

Why: OMPL draws every internal RNG's seed from one process-wide generator, so by
default a query's samples depend on how many OMPL objects earlier queries created
(a second world, a previous plan). We seed that generator once, with a fixed value,
before the first OMPL object exists, and then re-seed it at the start of each query
from the query's own seed, building all of the query's OMPL objects afterwards. A
query therefore sees the same seed sequence whatever ran before it in the process,
and the same in every process (seeds are derived with a hash that does not depend on
PYTHONHASHSEED). OMPL logs an error on every re-seed ("Random number generation
already started") although the re-seed works; we mute the log around the call.

Every seed and random stream of a run is derived here, from the run's seed and a key
naming what is drawn (:func:`derive_seed` for OMPL queries, :func:`stream` and
:func:`sub_seed` for refinement's samplers). Why a key and not one Generator threaded
through everything: backtracking and replanning change *how many* samples each step
draws, which would shift every later draw; a stream keyed by what is being sampled
(task plan, step, attempt) keeps each choice reproducible on its own. The key's text
is one encoding (:func:`_key`); the digests differ (blake2b for OMPL seeds, sha256
for the samplers) because every shipped bundle's bytes depend on both: unifying them
changes every plan.
"""

from __future__ import annotations

import hashlib
from types import ModuleType
from typing import Any

import numpy as np

_FIRST_SEED = 20240601
_state: dict[str, Any] = {}


def ompl() -> tuple[ModuleType, ModuleType, ModuleType]:
    """(ompl.base, ompl.geometric, ompl.util), imported on first use, logs at WARN,
    the global generator seeded before any OMPL object is created."""
    if not _state:
        from ompl import base, geometric, util

        util.setLogLevel(util.LOG_WARN)
        util.RNG.setSeed(_FIRST_SEED)
        _state.update(base=base, geometric=geometric, util=util)
    return _state["base"], _state["geometric"], _state["util"]


def _key(seed: int, labels: tuple[object, ...]) -> bytes:
    """The text a seed is derived from: never Python's salted ``hash``."""
    return repr((int(seed), *[str(x) for x in labels])).encode()


def derive_seed(seed: int, *labels: object) -> int:
    """A seed in [1, 2**31 - 1] from ``seed`` and labels; stable across processes and
    Python versions (OMPL ignores 0, so 0 never comes out)."""
    digest = hashlib.blake2b(_key(seed, labels), digest_size=8).digest()
    return int.from_bytes(digest, "little") % (2**31 - 2) + 1


def stream(seed: int, *key: object) -> np.random.Generator:
    """A numpy Generator of its own for (seed, key): a sampler's random stream."""
    digest = hashlib.sha256(_key(seed, key)).digest()
    words = [int.from_bytes(digest[i:i + 4], "little") for i in range(0, 16, 4)]
    return np.random.default_rng(np.random.SeedSequence(words))


def sub_seed(seed: int, *key: object) -> int:
    """A positive 31-bit integer seed (OMPL ignores 0) for this key, from the samplers'
    digest."""
    digest = hashlib.sha256(_key(seed, key)).digest()
    return int.from_bytes(digest[:4], "little") % (2**31 - 2) + 1


def reseed(seed: int) -> None:
    """Restart OMPL's seed generator at ``seed`` (1 <= seed < 2**31), silently.
    Call it before creating a query's OMPL objects; objects created earlier keep
    their own generators."""
    if not 1 <= seed < 2**31:
        raise ValueError(f"OMPL seeds must be in [1, 2**31), got {seed}")
    _, _, util = ompl()
    level = util.getLogLevel()
    util.setLogLevel(util.LOG_NONE)
    try:
        util.RNG.setSeed(seed)
    finally:
        util.setLogLevel(level)
