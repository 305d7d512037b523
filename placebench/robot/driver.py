"""The robot driver: one object giving the pipeline the PR2's base, torso, head, arms and grippers.

The thesis's RobotBaseDriver, RobotHeadDriver, RobotGripperDriver and RobotSensors map onto
:attr:`RobotDriver.base`, :attr:`RobotDriver.head`, :meth:`RobotDriver.gripper` and
:attr:`RobotDriver.sensors`.
"""

from __future__ import annotations

from placebench.constants import DRIVER, DriverTolerance
from placebench.robot.arm import Arm
from placebench.robot.base import Base
from placebench.robot.grasp import GraspMode
from placebench.robot.gripper import Gripper
from placebench.robot.head import Head
from placebench.robot.names import Side
from placebench.robot.sensors import Sensors
from placebench.robot.torso import Torso
from placebench.sim.simulation import Simulation


class RobotDriver:
    """Commands and senses the simulated PR2.

    Args:
        sim: The simulation holding a model with the PR2 in it.
        grasp_mode: How closed grippers hold objects (``physical`` or ``assisted``).
        tolerance: Convergence tolerances of the blocking commands.
    """

    def __init__(
        self,
        sim: Simulation,
        grasp_mode: GraspMode | str = GraspMode.PHYSICAL,
        tolerance: DriverTolerance = DRIVER,
    ) -> None:
        mode = GraspMode.parse(grasp_mode)
        self.sim = sim
        self.base = Base(sim, tolerance)
        self.torso = Torso(sim, tolerance)
        self.head = Head(sim, tolerance)
        self._arms = {side: Arm(sim, side, tolerance) for side in Side}
        self._grippers = {side: Gripper(sim, side, mode, tolerance) for side in Side}
        self.sensors = Sensors(sim)

    def arm(self, side: Side | str) -> Arm:
        """The arm on ``side`` (``"left"``/``"right"`` or a :class:`Side`)."""
        return self._arms[Side.parse(side)]

    def gripper(self, side: Side | str) -> Gripper:
        """The gripper on ``side``."""
        return self._grippers[Side.parse(side)]
