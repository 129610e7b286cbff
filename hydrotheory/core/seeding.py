"""Seed derivation, in one place: every random stream of the package comes from here.

All streams are ``Generator(PCG64(SeedSequence(seed, spawn_key=key)))``: stream ``key``
under root ``seed`` is the same whatever else is drawn, by whichever process, in whatever
order (``SeedSequence.spawn`` semantics).  Integer seeds handed to other tools are 63-bit
words drawn from a SeedSequence.
"""
from __future__ import annotations

import hashlib

import numpy as np

__all__ = ["stream", "child_seed", "keyed_seed"]


def stream(seed: int, key: tuple = ()) -> np.random.Generator:
    """The random stream ``key`` under root ``seed``, e.g. (episode,) or (run, phase, episode)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=tuple(int(k) for k in key))))


def child_seed(seed: int, index: int) -> int:
    """An independent integer seed: child ``index`` of ``SeedSequence(seed)`` (63 bits)."""
    state = np.random.SeedSequence(seed, spawn_key=(index,)).generate_state(1, np.uint64)
    return int(state[0] >> np.uint64(1))


def keyed_seed(seed: int, blob: bytes) -> int:
    """A 63-bit seed from (seed, bytes): SeedSequence over the seed and 128 bits of SHA-256(blob)."""
    words = np.frombuffer(hashlib.sha256(blob).digest()[:16], dtype="<u4").tolist()
    state = np.random.SeedSequence([int(seed), *words]).generate_state(2, dtype=np.uint64)
    return int(state[0] >> np.uint64(1))
