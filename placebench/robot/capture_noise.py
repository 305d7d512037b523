"""The head Kinect's noise streams: one independent generator per capture.

A trial hands its :class:`~placebench.robot.interface.RobotInterface` a :class:`CaptureNoise`
made from its ``SENSORS`` seed. The pipeline names the running stage (:meth:`CaptureNoise.begin`);
the k-th capture of that stage draws its noise from the child stream (stage, k). Taking one view
more in one stage therefore changes no other capture's noise and no stage's own draws. A stage
run a second time (Module 1 after a hand-over) goes on counting: its captures draw new noise.
"""

from __future__ import annotations

import numpy as np

from placebench.seeding import child_rng


class CaptureNoise:
    """Per-capture noise generators, keyed by (stage, capture index).

    Args:
        seed: The trial's sensor seed (default: a fixed seed, for tools and tests).
    """

    def __init__(self, seed: np.random.SeedSequence | None = None) -> None:
        self._seed = seed if seed is not None else np.random.SeedSequence(0)
        self._stage = ""
        self._counts: dict[str, int] = {}

    def begin(self, stage: str) -> None:
        """Starts the captures of ``stage`` (its first capture is index 0; a second run goes on)."""
        self._stage = stage

    def next(self) -> np.random.Generator:
        """The generator of the next capture."""
        count = self._counts.get(self._stage, 0)
        self._counts[self._stage] = count + 1
        return child_rng(self._seed, self._stage, count)
