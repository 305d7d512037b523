"""Detection of a diverging simulation (NaN state, MuJoCo warnings, energy blow-up)."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from placebench.constants import STABILITY, StabilityTolerance
from placebench.exceptions import SimulationUnstableError

#: MuJoCo runtime warnings that mean the state can no longer be trusted.
FATAL_WARNINGS: tuple[mujoco.mjtWarning, ...] = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_CONTACTFULL,
    mujoco.mjtWarning.mjWARN_CNSTRFULL,
)


def kinetic_energy(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """Kinetic energy ``0.5 qvel^T M qvel`` of the whole system, in joules.

    Uses the mass matrix of the last forward pass, so it costs one sparse product.
    """
    mv = np.empty(model.nv)
    mujoco.mj_mulM(model, data, mv, data.qvel)
    return 0.5 * float(np.dot(data.qvel, mv))


class StabilityMonitor:
    """Raises :class:`SimulationUnstableError` as soon as a simulation diverges.

    Args:
        model: The simulated model.
        tolerance: Thresholds on energy and speed.
    """

    #: Kinetic energy and qpos finiteness are checked on every this many calls of :meth:`check`
    #: (the rest runs on every call); a blow-up that spares the speed check is caught in 0.1 s.
    ENERGY_CHECK_EVERY = 10

    def __init__(self, model: mujoco.MjModel, tolerance: StabilityTolerance = STABILITY) -> None:
        self._model = model
        self._tol = tolerance
        self._warning_ids = np.array([int(w) for w in FATAL_WARNINGS], dtype=int)
        self._warning_counts = np.zeros(len(FATAL_WARNINGS), dtype=int)
        self._mv = np.empty(model.nv)
        self._calls = 0

    def reset(self, data: mujoco.MjData) -> None:
        """Takes the current warning counters as the baseline."""
        self._warning_counts = data.warning.number[self._warning_ids].copy()
        self._calls = 0

    def check(self, data: mujoco.MjData) -> None:
        """Checks the state after a block of steps (a few microseconds: it runs every tick).

        Raises:
            SimulationUnstableError: With the first reason found.
        """
        counts = data.warning.number[self._warning_ids]
        if np.any(counts > self._warning_counts):
            new = np.flatnonzero(counts > self._warning_counts)
            self._warning_counts = counts.copy()
            names = [FATAL_WARNINGS[i].name for i in new]
            raise SimulationUnstableError(f"MuJoCo warning {', '.join(names)}", data.time)
        qvel = data.qvel
        # One dot product: NaN and Inf propagate, and |v|_inf <= |v|_2. (MuJoCo itself warns
        # with mjWARN_BADQPOS/BADQVEL on non-finite state, which the check above catches.)
        speed_sq = float(np.dot(qvel, qvel))
        if not math.isfinite(speed_sq):
            raise SimulationUnstableError("non-finite qvel", data.time)
        if speed_sq > self._tol.max_speed**2:
            dof = int(np.argmax(np.abs(qvel)))
            speed = abs(float(qvel[dof]))
            if speed > self._tol.max_speed:
                joint = mujoco.mj_id2name(
                    self._model, mujoco.mjtObj.mjOBJ_JOINT, int(self._model.dof_jntid[dof])
                )
                raise SimulationUnstableError(
                    f"speed {speed:.1f} of dof {dof} (joint {joint!r}) exceeds {self._tol.max_speed}",
                    data.time,
                )
        self._calls += 1
        if self._calls % self.ENERGY_CHECK_EVERY:
            return
        if not math.isfinite(float(np.dot(data.qpos, data.qpos))):
            raise SimulationUnstableError("non-finite qpos", data.time)
        mujoco.mj_mulM(self._model, data, self._mv, qvel)
        energy = 0.5 * float(np.dot(qvel, self._mv))
        if energy > self._tol.max_kinetic_energy:
            raise SimulationUnstableError(
                f"kinetic energy {energy:.1f} J exceeds {self._tol.max_kinetic_energy} J", data.time
            )
