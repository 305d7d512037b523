"""Joint-space trajectories the arm driver follows."""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.exceptions import InvalidTrajectoryError

#: Seconds the arm driver takes to come up to speed from rest, and back down to rest, on every
#: move (:meth:`JointTrajectory.through`'s ``ramp``). A trajectory timed by the velocity limits
#: alone starts and stops with a jump in speed, and the servo's kick shifts a held object in the
#: fingers: with the scan at 0.6 of the limits, four more of 200 ``basic`` trials ended with the
#: fingers on the table beside an upright object (README, issue 23).
SPEED_RAMP = 0.3


@dataclass(frozen=True)
class JointTrajectory:
    """Time-stamped joint waypoints, linearly interpolated between samples.

    Attributes:
        times: Waypoint times relative to the trajectory's start, in seconds, shape (N,),
            strictly increasing, starting at 0.
        positions: Joint positions at each time, shape (N, J), in rad (or m).
    """

    times: NDArray[np.float64]
    positions: NDArray[np.float64]

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=float)
        q = np.asarray(self.positions, dtype=float)
        if t.ndim != 1 or t.size < 1:
            raise InvalidTrajectoryError(f"times must have shape (N,) with N >= 1, got {t.shape}")
        if q.ndim != 2 or q.shape[0] != t.size:
            raise InvalidTrajectoryError(f"positions must have shape (N={t.size}, J), got {q.shape}")
        if not (np.isfinite(t).all() and np.isfinite(q).all()):
            raise InvalidTrajectoryError("times and positions must be finite (no NaN or Inf)")
        if abs(t[0]) > 1e-12:
            raise InvalidTrajectoryError(f"times must start at 0, got {t[0]}")
        if np.any(np.diff(t) <= 0):
            raise InvalidTrajectoryError("times must be strictly increasing")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "positions", q)
        # Caches for the fast per-tick sample(): Python floats for bisect, segment slopes.
        object.__setattr__(self, "_t_list", t.tolist())
        object.__setattr__(self, "_slopes", np.diff(q, axis=0) / np.diff(t)[:, None])

    @property
    def duration(self) -> float:
        """Total duration, in seconds."""
        return float(self.times[-1])

    @property
    def num_joints(self) -> int:
        """Number of joints J."""
        return int(self.positions.shape[1])

    def sample(self, t: float) -> NDArray[np.float64]:
        """Interpolated positions at time ``t`` (clamped to the ends), shape (J,)."""
        times: list[float] = self._t_list  # type: ignore[attr-defined]
        if t <= 0.0:
            return self.positions[0].copy()
        if t >= times[-1]:
            return self.positions[-1].copy()
        i = bisect.bisect_right(times, t) - 1
        return self.positions[i] + (t - times[i]) * self._slopes[i]  # type: ignore[attr-defined]

    def velocity(self, t: float) -> NDArray[np.float64]:
        """The reference velocity at time ``t``: the slope of its segment (zero past the ends), shape (J,)."""
        return self.state(t)[1]

    def state(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """:meth:`sample` and :meth:`velocity` at ``t`` with one search (the servo's per-tick call)."""
        times: list[float] = self._t_list  # type: ignore[attr-defined]
        if t < 0.0 or t >= times[-1]:
            return self.sample(t), np.zeros(self.positions.shape[1])
        i = bisect.bisect_right(times, t) - 1
        slope: NDArray[np.float64] = self._slopes[i]  # type: ignore[attr-defined]
        position = self.positions[0].copy() if t <= 0.0 else self.positions[i] + (t - times[i]) * slope
        return position, slope.copy()

    @staticmethod
    def through(
        waypoints: ArrayLike, velocity_limits: ArrayLike, speed_scale: float = 0.5, ramp: float = 0.0
    ) -> JointTrajectory:
        """Times a path through waypoints so no joint exceeds its velocity limit.

        Each segment takes the time its slowest joint needs at ``speed_scale`` times its limit.

        Args:
            waypoints: Joint positions, shape (N, J), N >= 1.
            velocity_limits: Per-joint speed limits, shape (J,), in rad/s (or m/s).
            speed_scale: Fraction of the limits to use, in (0, 1].
            ramp: Seconds over which the speed along the path rises from rest at the start, and
                falls to rest at the end (0: it jumps, as the timing alone gives). The path is
                the same polyline; the trajectory takes ``ramp`` seconds longer.

        Returns:
            The timed trajectory.
        """
        q = np.atleast_2d(np.asarray(waypoints, dtype=float))
        vmax = np.asarray(velocity_limits, dtype=float).reshape(-1)
        if not 0.0 < speed_scale <= 1.0:
            raise InvalidTrajectoryError(f"speed_scale must be in (0, 1], got {speed_scale}")
        if vmax.shape != (q.shape[1],) or np.any(vmax <= 0):
            raise InvalidTrajectoryError(
                f"velocity_limits must be {q.shape[1]} positive values, got {vmax.tolist()}"
            )
        if ramp < 0 or not np.isfinite(ramp):
            raise InvalidTrajectoryError(f"ramp must be >= 0 s, got {ramp}")
        seg = np.max(np.abs(np.diff(q, axis=0)) / (vmax * speed_scale), axis=1, initial=0.0)
        seg = np.maximum(seg, 1e-3)
        times = np.concatenate([[0.0], np.cumsum(seg)])
        if ramp == 0 or len(q) < 2:
            return JointTrajectory(times, q)
        return _ramped(JointTrajectory(times, q), ramp)


#: Samples per ramp of a ramped trajectory (besides the waypoints the ramp passes).
RAMP_SAMPLES = 8


def _ramped(nominal: JointTrajectory, ramp: float) -> JointTrajectory:
    """``nominal`` with its progress ``tau(t)`` ramped from and to rest over ``ramp`` seconds.

    The rate ``dtau/dt`` rises linearly from 0 to 1 over the first ``r = min(ramp, T)`` seconds
    and falls back to 0 over the last ``r`` (``T`` the nominal duration), so the trajectory takes
    ``T + r``. It is sampled at ``RAMP_SAMPLES`` times per ramp and at every nominal waypoint, so
    its polyline is the nominal one.
    """
    total = nominal.duration
    r = min(ramp, total)
    end = total + r

    def tau(t: NDArray[np.float64]) -> NDArray[np.float64]:
        t = np.clip(t, 0.0, end)
        rise = t * t / (2.0 * r)
        cruise = t - r / 2.0
        fall = total - (end - t) ** 2 / (2.0 * r)
        return np.where(t < r, rise, np.where(t > end - r, fall, cruise))

    def time_of(p: NDArray[np.float64]) -> NDArray[np.float64]:  # the inverse of tau
        head = np.sqrt(2.0 * r * np.clip(p, 0.0, None))
        tail = end - np.sqrt(2.0 * r * np.clip(total - p, 0.0, None))
        return np.where(p < r / 2.0, head, np.where(p > total - r / 2.0, tail, p + r / 2.0))

    grid = np.linspace(0.0, r, RAMP_SAMPLES + 1)
    t = np.unique(np.concatenate([grid, end - grid, time_of(nominal.times)]))
    t = t[np.concatenate([[True], np.diff(t) > 1e-9])]
    t[0], t[-1] = 0.0, end
    return JointTrajectory(t, np.stack([nominal.sample(float(p)) for p in tau(t)]))
