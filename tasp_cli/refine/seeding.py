"""Deterministic random streams: one numpy Generator per (seed, purpose) key.

Why not one Generator threaded through everything: backtracking and replanning
change *how many* samples each step draws, which would shift every later draw. A
stream keyed by what is being sampled (task plan, step, attempt) keeps each choice
reproducible on its own, and never depends on Python's salted ``hash``.
"""

from __future__ import annotations

import hashlib

import numpy as np


def stream(seed: int, *key: object) -> np.random.Generator:
    digest = hashlib.sha256(repr((int(seed), *[str(k) for k in key])).encode()).digest()
    words = [int.from_bytes(digest[i:i + 4], "little") for i in range(0, 16, 4)]
    return np.random.default_rng(np.random.SeedSequence(words))


def sub_seed(seed: int, *key: object) -> int:
    """A positive 31-bit integer seed (for OMPL, which ignores 0) for this key."""
    digest = hashlib.sha256(repr((int(seed), *[str(k) for k in key])).encode()).digest()
    return int.from_bytes(digest[:4], "little") % (2**31 - 2) + 1
