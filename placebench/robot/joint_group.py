"""Indexing of a group of position-actuated joints (addresses, limits, actuators)."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.exceptions import ModelError
from placebench.robot.limits import VELOCITY_LIMITS
from placebench.sim.mjcf import element_id


class JointGroup:
    """The model addresses of a set of joints driven by position actuators of the same names.

    Args:
        model: The compiled model.
        joints: Joint names; each must have a position actuator with the same name.

    Raises:
        MissingElementError: If a joint or its actuator is missing.
    """

    def __init__(self, model: mujoco.MjModel, joints: Sequence[str]) -> None:
        self.names = tuple(joints)
        jid = [element_id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in self.names]
        self.qadr: NDArray[np.int_] = np.array([model.jnt_qposadr[j] for j in jid], dtype=int)
        self.vadr: NDArray[np.int_] = np.array([model.jnt_dofadr[j] for j in jid], dtype=int)
        self.actuators: NDArray[np.int_] = np.array(
            [element_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, j) for j in self.names], dtype=int
        )
        # A position actuator with damping (MJCF ``kv``) pulls with kp (ctrl - q) - kv qdot: a
        # command led by kv / kp times the reference velocity makes that kp e + kv de/dt, the PD
        # on the tracking error a PR2 joint controller runs (no lag while following a motion).
        kp = np.array([model.actuator_gainprm[a, 0] for a in self.actuators], dtype=float)
        kv = np.array([-model.actuator_biasprm[a, 2] for a in self.actuators], dtype=float)
        #: Seconds of reference velocity to add to a position command, per joint (kv / kp).
        self.velocity_lead: NDArray[np.float64] = np.divide(kv, kp, out=np.zeros_like(kp), where=kp > 0)
        # Contiguous addresses are indexed by slices: views, several times cheaper per tick.
        self.qpos_index: slice | NDArray[np.int_] = _as_slice(self.qadr)
        self.qvel_index: slice | NDArray[np.int_] = _as_slice(self.vadr)
        self.ctrl_index: slice | NDArray[np.int_] = _as_slice(self.actuators)
        limited = np.array([bool(model.jnt_limited[j]) for j in jid])
        rng = np.array([model.jnt_range[j] for j in jid], dtype=float)
        self.lower: NDArray[np.float64] = np.where(limited, rng[:, 0], -np.inf)
        self.upper: NDArray[np.float64] = np.where(limited, rng[:, 1], np.inf)
        missing = [n for n in self.names if n not in VELOCITY_LIMITS]
        if missing:
            raise ModelError(f"no velocity limit known for joints {missing}")
        self.velocity_limits: NDArray[np.float64] = np.array([VELOCITY_LIMITS[n] for n in self.names])

    def __len__(self) -> int:
        return len(self.names)

    def positions(self, data: mujoco.MjData) -> NDArray[np.float64]:
        """Current joint positions, shape (J,)."""
        return data.qpos[self.qpos_index].copy()

    def velocities(self, data: mujoco.MjData) -> NDArray[np.float64]:
        """Current joint velocities, shape (J,)."""
        return data.qvel[self.qvel_index].copy()

    def command(self, data: mujoco.MjData, q: NDArray[np.float64]) -> None:
        """Writes position targets ``q`` (shape (J,)) to the joints' actuators."""
        data.ctrl[self.ctrl_index] = q

    def clip(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Clips positions into the joint limits (continuous joints are left as they are)."""
        return np.clip(q, self.lower, self.upper)

    def within_limits(self, q: NDArray[np.float64], margin: float = 1e-9) -> bool:
        """Whether ``q`` respects every joint limit."""
        return bool(np.all(q >= self.lower - margin) and np.all(q <= self.upper + margin))


def _as_slice(index: NDArray[np.int_]) -> slice | NDArray[np.int_]:
    """A slice equal to ``index`` if it is a run of consecutive integers, else ``index``."""
    if index.size and np.all(np.diff(index) == 1):
        return slice(int(index[0]), int(index[-1]) + 1)
    return index
