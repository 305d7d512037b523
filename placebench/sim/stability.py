"""Detection of a diverging simulation (NaN state, MuJoCo warnings, energy blow-up)."""

from __future__ import annotations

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

    def __init__(self, model: mujoco.MjModel, tolerance: StabilityTolerance = STABILITY) -> None:
        self._model = model
        self._tol = tolerance
        self._warning_counts = np.zeros(len(FATAL_WARNINGS), dtype=int)

    def reset(self, data: mujoco.MjData) -> None:
        """Takes the current warning counters as the baseline."""
        self._warning_counts = np.array([data.warning[w].number for w in FATAL_WARNINGS])

    def check(self, data: mujoco.MjData) -> None:
        """Checks the state after a block of steps.

        Raises:
            SimulationUnstableError: With the first reason found.
        """
        counts = np.array([data.warning[w].number for w in FATAL_WARNINGS])
        new = counts > self._warning_counts
        if new.any():
            self._warning_counts = counts
            names = [FATAL_WARNINGS[i].name for i in np.flatnonzero(new)]
            raise SimulationUnstableError(f"MuJoCo warning {', '.join(names)}", data.time)
        if not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
            raise SimulationUnstableError("non-finite qpos or qvel", data.time)
        speed = float(np.max(np.abs(data.qvel))) if self._model.nv else 0.0
        if speed > self._tol.max_speed:
            dof = int(np.argmax(np.abs(data.qvel)))
            joint = mujoco.mj_id2name(self._model, mujoco.mjtObj.mjOBJ_JOINT,
                                      int(self._model.dof_jntid[dof]))
            raise SimulationUnstableError(
                f"speed {speed:.1f} of dof {dof} (joint {joint!r}) exceeds {self._tol.max_speed}",
                data.time,
            )
        energy = kinetic_energy(self._model, data)
        if energy > self._tol.max_kinetic_energy:
            raise SimulationUnstableError(
                f"kinetic energy {energy:.1f} J exceeds {self._tol.max_kinetic_energy} J", data.time
            )
