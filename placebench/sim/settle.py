"""The pose-window settle rule (benchmark version 1, README "Design notes").

A body is settled when, over the last ``window`` seconds of simulated time, it moved less than
``max_translation`` and turned less than ``max_rotation``. Instantaneous speeds are not used: MuJoCo's
soft contacts leave a light object resting on a face with an angular jitter near 0.03 rad/s.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from placebench.constants import SETTLE, SettleTolerance
from placebench.sim.mjcf import element_id
from placebench.sim.simulation import Simulation


@dataclass(frozen=True)
class SettleResult:
    """Outcome of waiting for bodies to settle.

    Attributes:
        settled: Whether all bodies met the rule before the timeout.
        elapsed: Simulated seconds waited.
        max_translation: Largest displacement over the final window, in metres.
        max_rotation: Largest rotation over the final window, in radians.
    """

    settled: bool
    elapsed: float
    max_translation: float
    max_rotation: float


class SettleMonitor:
    """Keeps a sliding window of body poses and applies the settle rule.

    Args:
        body_ids: Ids of the bodies to watch.
        tolerance: The settle rule's thresholds.
    """

    def __init__(self, body_ids: Sequence[int], tolerance: SettleTolerance = SETTLE) -> None:
        self._ids = np.asarray(body_ids, dtype=int)
        self._tol = tolerance
        self._samples: deque[tuple[float, np.ndarray, np.ndarray]] = deque()

    def clear(self) -> None:
        """Forgets all recorded poses."""
        self._samples.clear()

    def record(self, data: mujoco.MjData) -> None:
        """Records the bodies' current poses; drops samples older than the window."""
        t = float(data.time)
        self._samples.append((t, data.xpos[self._ids].copy(), data.xquat[self._ids].copy()))
        while len(self._samples) > 1 and self._samples[1][0] <= t - self._tol.window + 1e-9:
            self._samples.popleft()

    def motion(self) -> tuple[float, float]:
        """Largest translation (m) and rotation (rad) of any body relative to its latest pose."""
        if not self._samples:
            return float("inf"), float("inf")
        _, p_last, q_last = self._samples[-1]
        # All samples at once, shapes (S, B, 3) and (S, B, 4): the same element-wise arithmetic
        # as one sample at a time, so the same values, at a tenth of the cost per control tick.
        p = np.array([sample[1] for sample in self._samples])
        q = np.array([sample[2] for sample in self._samples])
        max_t = float(np.max(np.linalg.norm(p - p_last, axis=2)))
        dots = np.clip(np.abs(np.sum(q * q_last, axis=2)), 0.0, 1.0)
        return max_t, float(np.max(2.0 * np.arccos(dots)))

    def covers_window(self) -> bool:
        """Whether the recorded samples span a whole window."""
        if not self._samples:
            return False
        return self._samples[-1][0] - self._samples[0][0] >= self._tol.window - 1e-9

    def settled(self) -> bool:
        """Whether the settle rule holds over the recorded window."""
        if not self.covers_window():
            return False
        max_t, max_r = self.motion()
        return max_t < self._tol.max_translation and max_r < self._tol.max_rotation


def wait_until_settled(
    sim: Simulation,
    bodies: Sequence[str],
    tolerance: SettleTolerance = SETTLE,
    timeout: float | None = None,
) -> SettleResult:
    """Steps the simulation until the named bodies settle, or the timeout passes.

    Args:
        sim: The simulation to step.
        bodies: Names of the bodies that must settle.
        tolerance: The settle rule.
        timeout: Simulated seconds to wait; the rule's own timeout by default.

    Returns:
        The settle result.
    """
    ids = [element_id(sim.model, mujoco.mjtObj.mjOBJ_BODY, b) for b in bodies]
    monitor = SettleMonitor(ids, tolerance)
    limit = tolerance.timeout if timeout is None else timeout
    start = sim.time
    monitor.record(sim.data)

    def done() -> bool:
        monitor.record(sim.data)
        return monitor.settled()

    ok = sim.run_until(done, limit)
    max_t, max_r = monitor.motion()
    return SettleResult(ok, sim.time - start, max_t, max_r)
