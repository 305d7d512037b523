"""The torso lift: a slow prismatic joint, 0 to 0.33 m."""

from __future__ import annotations

from dataclasses import dataclass

from placebench.constants import DRIVER, DriverTolerance
from placebench.exceptions import DriverError
from placebench.robot.joint_group import JointGroup
from placebench.robot.names import TORSO_JOINT
from placebench.sim.controller import Controller
from placebench.sim.simulation import Simulation


@dataclass(frozen=True)
class TorsoMotionResult:
    """Outcome of a torso motion.

    Attributes:
        reached: Whether the torso ended within tolerance of the goal.
        height: Final torso lift, in metres.
        duration: Simulated seconds the motion took.
    """

    reached: bool
    height: float
    duration: float


class TorsoController(Controller):
    """Moves the torso's position target toward a goal at the joint's velocity limit."""

    def __init__(self, joints: JointGroup) -> None:
        self._joints = joints
        self.goal: float | None = None
        self._target: float | None = None

    def update(self, sim: Simulation) -> None:
        """Advances the rate-limited position target by one control period."""
        if self.goal is None:
            return
        if self._target is None:
            self._target = float(self._joints.positions(sim.data)[0])
        step = float(self._joints.velocity_limits[0]) * sim.control_period
        delta = max(-step, min(step, self.goal - self._target))
        self._target += delta
        sim.data.ctrl[self._joints.actuators[0]] = self._target


class Torso:
    """The torso part of the driver."""

    def __init__(self, sim: Simulation, tolerance: DriverTolerance = DRIVER) -> None:
        self._sim = sim
        self._tol = tolerance
        self.joints = JointGroup(sim.model, [TORSO_JOINT])
        self.controller = TorsoController(self.joints)
        sim.add_controller(self.controller)

    def height(self) -> float:
        """Current torso lift, in metres."""
        return float(self.joints.positions(self._sim.data)[0])

    def move_to(self, height: float, timeout: float | None = None, wait: bool = True) -> TorsoMotionResult:
        """Moves the torso to ``height`` at its velocity limit (0.013 m/s on the PR2).

        Args:
            height: Target lift in metres, within the joint range.
            timeout: Simulated seconds allowed; by default the time at the limit plus 3 s.
            wait: If False, sets the goal and returns at once.

        Raises:
            DriverError: If the height is outside the joint's range.
        """
        lo, hi = float(self.joints.lower[0]), float(self.joints.upper[0])
        if not lo <= height <= hi:
            raise DriverError(f"torso height {height} m is outside its range [{lo}, {hi}] m")
        self.controller._target = None
        self.controller.goal = height
        if timeout is None:
            timeout = abs(height - self.height()) / float(self.joints.velocity_limits[0]) + 3.0
        t0 = self._sim.time

        def reached() -> bool:
            target = self.controller._target
            return (
                target is not None
                and abs(target - height) < 1e-9
                and abs(self.height() - height) < self._tol.torso_position
            )

        if wait:
            self._sim.run_until(reached, timeout)
        return TorsoMotionResult(reached(), self.height(), self._sim.time - t0)
