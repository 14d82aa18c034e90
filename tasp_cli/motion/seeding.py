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
"""

from __future__ import annotations

import hashlib
from types import ModuleType
from typing import Any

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


def derive_seed(seed: int, *labels: object) -> int:
    """A seed in [1, 2**31 - 1] from ``seed`` and labels; stable across processes and
    Python versions (OMPL ignores 0, so 0 never comes out)."""
    text = repr((int(seed), *[str(x) for x in labels])).encode()
    digest = hashlib.blake2b(text, digest_size=8).digest()
    return int.from_bytes(digest, "little") % (2**31 - 2) + 1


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
