"""The robot's proprioception: joint states (the thesis's RobotSensors)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.sim.simulation import Simulation


@dataclass(frozen=True)
class JointStates:
    """A snapshot of every robot joint, like ROS's ``sensor_msgs/JointState``.

    Attributes:
        time: Simulated time of the snapshot, in seconds.
        names: Joint names, length J.
        positions: Positions, shape (J,), rad or m.
        velocities: Velocities, shape (J,), rad/s or m/s.
        efforts: Actuator forces acting on each joint, shape (J,), N·m or N.
    """

    time: float
    names: tuple[str, ...]
    positions: NDArray[np.float64]
    velocities: NDArray[np.float64]
    efforts: NDArray[np.float64]

    def position(self, name: str) -> float:
        """Position of the named joint."""
        return float(self.positions[self.names.index(name)])


class Sensors:
    """Reads the robot's joint states (the head camera lives in ``placebench.perception``).

    Only the robot's own one-dof joints are reported; free joints of scene objects are not.
    """

    def __init__(self, sim: Simulation) -> None:
        self._sim = sim
        m = sim.model
        one_dof = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        ids = [j for j in range(m.njnt) if int(m.jnt_type[j]) in one_dof]
        self._names = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or "" for j in ids)
        self._qadr = np.array([m.jnt_qposadr[j] for j in ids], dtype=int)
        self._vadr = np.array([m.jnt_dofadr[j] for j in ids], dtype=int)

    def joint_states(self) -> JointStates:
        """The current joint states."""
        d = self._sim.data
        return JointStates(
            time=float(d.time),
            names=self._names,
            positions=d.qpos[self._qadr].copy(),
            velocities=d.qvel[self._vadr].copy(),
            efforts=d.qfrc_actuator[self._vadr].copy(),
        )
