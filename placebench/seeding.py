"""Trial seeds: derived from (master seed, suite, trial index) only.

Never from the worker count, the completion order or the time: the same command gives the same
per-trial outcomes with 1 or 8 workers.
"""

from __future__ import annotations

import hashlib
from enum import Enum

import numpy as np


def suite_key(suite: str) -> int:
    """A stable 64-bit integer for a suite name (SHA-256 based; Python's hash() is salted)."""
    return int.from_bytes(hashlib.sha256(suite.encode("utf-8")).digest()[:8], "little")


def trial_seed_sequence(master_seed: int, suite: str, trial: int) -> np.random.SeedSequence:
    """The seed sequence of one trial.

    Args:
        master_seed: The run's master seed (>= 0).
        suite: Suite name.
        trial: Trial index (>= 0).
    """
    if master_seed < 0 or trial < 0:
        raise ValueError(f"master seed and trial index must be >= 0, got {master_seed}, {trial}")
    return np.random.SeedSequence([master_seed, suite_key(suite), trial])


def trial_seed(master_seed: int, suite: str, trial: int) -> int:
    """The trial's seed as one 63-bit integer (stored in results)."""
    return int(trial_seed_sequence(master_seed, suite, trial).generate_state(2, np.uint64)[0] >> 1)


def trial_rng(master_seed: int, suite: str, trial: int) -> np.random.Generator:
    """The trial's random generator (PCG64)."""
    return np.random.default_rng(trial_seed_sequence(master_seed, suite, trial))


class Stream(Enum):
    """Independent random streams of one trial (the scene generator uses :func:`trial_rng`).

    ``PIPELINE`` is split further, one stream per stage (:func:`child_rng` keyed by the stage's
    name), and ``SENSORS`` one per head capture (keyed by the stage and the capture's index in
    it): changing one stage's algorithm, or how many views it takes, leaves every other stage's
    draws and every other capture's noise as they were (common random numbers).
    """

    PIPELINE = 1
    JUDGE = 2
    SENSORS = 3


def stable_key(name: str) -> int:
    """A stable 32-bit key for a name (SHA-256 based), for spawning child streams by name."""
    return int.from_bytes(hashlib.sha256(name.encode("utf-8")).digest()[:4], "little")


def stream_seed(master_seed: int, suite: str, trial: int, stream: Stream) -> np.random.SeedSequence:
    """The seed sequence of one of the trial's streams (see :func:`stream_rng`)."""
    base = trial_seed_sequence(master_seed, suite, trial)
    return np.random.SeedSequence(base.entropy, spawn_key=(stream.value,))


def child_rng(seed: np.random.SeedSequence, *keys: str | int) -> np.random.Generator:
    """A generator of the child of ``seed`` named by ``keys`` (names hashed by :func:`stable_key`).

    The same keys give the same draws whatever else has drawn from ``seed`` or its other children.
    """
    spawn = tuple(k if isinstance(k, int) else stable_key(k) for k in keys)
    return np.random.default_rng(np.random.SeedSequence(seed.entropy, spawn_key=(*seed.spawn_key, *spawn)))


def stream_rng(master_seed: int, suite: str, trial: int, stream: Stream) -> np.random.Generator:
    """A generator independent of the scene's, for one consumer of the trial (PCG64).

    Adding a consumer never changes what another draws, so a new stage's random choices leave the
    scene and the judge of every trial as they were.
    """
    return np.random.default_rng(stream_seed(master_seed, suite, trial, stream))
