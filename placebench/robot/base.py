"""The omnidirectional base: go to a planar pose (the thesis's RobotBaseDriver / GoToPose)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from placebench.constants import DRIVER, DriverTolerance
from placebench.geometry.pose import PlanarPose, wrap_angle
from placebench.robot.limits import BASE_MAX_ANGULAR_SPEED, BASE_MAX_LINEAR_SPEED
from placebench.robot.names import BASE_JOINTS
from placebench.sim.controller import Controller
from placebench.sim.mjcf import element_id
from placebench.sim.simulation import Simulation


@dataclass(frozen=True)
class BaseMotionResult:
    """Outcome of a base motion.

    Attributes:
        reached: Whether the base ended within tolerance of the goal.
        position_error: Final distance to the goal, in metres.
        yaw_error: Final absolute heading error, in radians.
        duration: Simulated seconds the motion took.
    """

    reached: bool
    position_error: float
    yaw_error: float
    duration: float


#: The base controller's proportional gain, 1/s (position and heading alike).
BASE_GAIN = 2.0


def commanded_velocity(
    here: PlanarPose,
    goal: PlanarPose,
    gain: float = BASE_GAIN,
    max_linear_speed: float = BASE_MAX_LINEAR_SPEED,
    max_angular_speed: float = BASE_MAX_ANGULAR_SPEED,
) -> tuple[float, float, float]:
    """The world-frame velocity ``(vx, vy, wz)`` the controller commands at ``here`` for ``goal``.

    Proportional in position and heading, the speed clipped to ``max_linear_speed`` (m/s) and
    the turn rate to ``max_angular_speed`` (rad/s); :class:`BaseController` writes it, and
    :func:`~placebench.motion.base_sweep.leg_poses` predicts a drive with it.
    """
    return clip_velocity(
        gain * (goal.x - here.x),
        gain * (goal.y - here.y),
        gain * here.yaw_error_to(goal),
        max_linear_speed,
        max_angular_speed,
    )


def clip_velocity(
    vx: float, vy: float, wz: float, max_linear_speed: float, max_angular_speed: float
) -> tuple[float, float, float]:
    """``(vx, vy, wz)`` with the speed and the turn rate clipped to their limits.

    Units: m/s and rad/s, the limits' as the velocity's.
    """
    v = np.array([vx, vy])
    speed = float(np.linalg.norm(v))
    if speed > max_linear_speed:
        v *= max_linear_speed / speed
    return float(v[0]), float(v[1]), max(-max_angular_speed, min(max_angular_speed, wz))


class BaseController(Controller):
    """Proportional pose controller commanding the base's velocity actuators (world frame).

    Args:
        sim: The simulation.
        gain: Proportional gain, in 1/s, for both position and heading.
        max_linear_speed: Speed limit, in m/s.
        max_angular_speed: Turn-rate limit, in rad/s.
    """

    def __init__(
        self,
        sim: Simulation,
        gain: float = BASE_GAIN,
        max_linear_speed: float = BASE_MAX_LINEAR_SPEED,
        max_angular_speed: float = BASE_MAX_ANGULAR_SPEED,
    ) -> None:
        m = sim.model
        self._qadr = [int(m.jnt_qposadr[element_id(m, mujoco.mjtObj.mjOBJ_JOINT, j)]) for j in BASE_JOINTS]
        self._vadr = [int(m.jnt_dofadr[element_id(m, mujoco.mjtObj.mjOBJ_JOINT, j)]) for j in BASE_JOINTS]
        self._act = [element_id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, j) for j in BASE_JOINTS]
        self.gain = gain
        self.max_linear_speed = max_linear_speed
        self.max_angular_speed = max_angular_speed
        self.goal: PlanarPose | None = None

    def pose(self, data: mujoco.MjData) -> PlanarPose:
        """The base's current planar pose."""
        x, y, yaw = (float(data.qpos[a]) for a in self._qadr)
        return PlanarPose(x, y, wrap_angle(yaw))

    def velocity(self, data: mujoco.MjData) -> np.ndarray:
        """The base's world-frame velocity ``(vx, vy, wz)``, shape (3,), in m/s and rad/s."""
        return np.array([data.qvel[a] for a in self._vadr])

    def command(self, data: mujoco.MjData, vx: float, vy: float, wz: float) -> None:
        """Writes a world-frame velocity command (m/s, m/s, rad/s), clipped to the speed limits."""
        self._write(data, *clip_velocity(vx, vy, wz, self.max_linear_speed, self.max_angular_speed))

    def _write(self, data: mujoco.MjData, vx: float, vy: float, wz: float) -> None:
        """Writes an already clipped velocity command to the three actuators."""
        data.ctrl[self._act[0]] = vx
        data.ctrl[self._act[1]] = vy
        data.ctrl[self._act[2]] = wz

    def update(self, sim: Simulation) -> None:
        """Commands the velocity that drives the base toward its goal (zero without a goal)."""
        d = sim.data
        if self.goal is None:
            for a in self._act:
                d.ctrl[a] = 0.0
            return
        limits = (self.max_linear_speed, self.max_angular_speed)
        self._write(d, *commanded_velocity(self.pose(d), self.goal, self.gain, *limits))


class Base:
    """The PR2 base part of the driver.

    Args:
        sim: The simulation.
        tolerance: When a goal counts as reached.
    """

    def __init__(self, sim: Simulation, tolerance: DriverTolerance = DRIVER) -> None:
        self._sim = sim
        self._tol = tolerance
        self.controller = BaseController(sim)
        sim.add_controller(self.controller)

    def pose(self) -> PlanarPose:
        """The base's current pose on the floor."""
        return self.controller.pose(self._sim.data)

    def stop(self) -> None:
        """Holds the current pose."""
        self.controller.goal = self.pose()

    def go_to(self, goal: PlanarPose, timeout: float | None = None, wait: bool = True) -> BaseMotionResult:
        """Drives the base in a straight line to ``goal``.

        Args:
            goal: Target pose in the world (odometry) frame.
            timeout: Simulated seconds allowed; by default the straight-line time at the speed
                limits plus 5 s.
            wait: If False, sets the goal and returns at once (the motion continues as the
                simulation steps).

        Returns:
            The motion result (for ``wait=False``, the state at the time of the call).
        """
        start = self.pose()
        self.controller.goal = PlanarPose(goal.x, goal.y, wrap_angle(goal.yaw))
        if timeout is None:
            timeout = (
                start.distance_to(goal) / self.controller.max_linear_speed
                + abs(start.yaw_error_to(goal)) / self.controller.max_angular_speed
                + 5.0
            )
        t0 = self._sim.time
        if wait:
            self._sim.run_until(lambda: self._reached(goal), timeout)
        cur = self.pose()
        return BaseMotionResult(
            reached=self._reached(goal),
            position_error=cur.distance_to(goal),
            yaw_error=abs(cur.yaw_error_to(goal)),
            duration=self._sim.time - t0,
        )

    def _reached(self, goal: PlanarPose) -> bool:
        cur = self.pose()
        qvel = self.controller.velocity(self._sim.data)
        return (
            cur.distance_to(goal) < self._tol.base_position
            and abs(cur.yaw_error_to(goal)) < self._tol.base_yaw
            and float(np.linalg.norm(qvel[:2])) < 0.02
            and abs(float(qvel[2])) < math.radians(2.0)
        )
