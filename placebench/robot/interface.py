"""The narrow robot interface every pipeline stage works through.

A stage gets a :class:`RobotInterface`, never the :class:`~placebench.sim.simulation.Simulation`:
it can command the base, torso, head, arms and grippers, read joint states, the gripper pads'
forces and the head camera's depth images, wait, and read the clock. It holds the simulator only
in private slots, and no public attribute of it (or of the parts it hands out) leads to the
simulator's model or data, so a stage cannot read the object's, a table's or the clutter's true
pose through it (``tests/test_pipeline.py`` walks the attribute graph to prove it).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from placebench.robot.arm import Arm, TrackingResult
from placebench.robot.base import Base
from placebench.robot.driver import RobotDriver
from placebench.robot.gripper import Gripper
from placebench.robot.head import Head
from placebench.robot.kinect import DepthCamera, DepthFrame, DepthMode
from placebench.robot.names import Side
from placebench.robot.sensors import JointStates
from placebench.robot.torso import Torso
from placebench.robot.trajectory import JointTrajectory
from placebench.sim.simulation import Simulation

#: Default image size of each depth mode: Module 1 scans close up at the Kinect's full
#: resolution, the surface sweep looks far at a quarter of the pixels.
DEFAULT_RESOLUTION: dict[DepthMode, tuple[int, int]] = {
    DepthMode.NEAR: (640, 480),
    DepthMode.NORMAL: (320, 240),
}


class RobotInterface:
    """What a real PR2 offers its software: actuators, joint states, gripper forces, the Kinect.

    Args:
        sim: The simulation (kept private).
        driver: The robot driver on ``sim``.
        resolution: Image size per depth mode, ``(width, height)`` pixels.
    """

    __slots__ = ("_cameras", "_driver", "_resolution", "_sim")

    def __init__(
        self,
        sim: Simulation,
        driver: RobotDriver,
        resolution: dict[DepthMode, tuple[int, int]] | None = None,
    ) -> None:
        self._sim = sim
        self._driver = driver
        self._resolution = dict(DEFAULT_RESOLUTION if resolution is None else resolution)
        self._cameras: dict[DepthMode, DepthCamera] = {}

    @property
    def base(self) -> Base:
        """The omnidirectional base (odometry is its pose)."""
        return self._driver.base

    @property
    def torso(self) -> Torso:
        """The torso lift."""
        return self._driver.torso

    @property
    def head(self) -> Head:
        """The pan/tilt head."""
        return self._driver.head

    def arm(self, side: Side | str) -> Arm:
        """The arm on ``side``."""
        return self._driver.arm(side)

    def gripper(self, side: Side | str) -> Gripper:
        """The gripper on ``side`` (its state includes the pads' forces)."""
        return self._driver.gripper(side)

    def joint_states(self) -> JointStates:
        """Every robot joint's position, velocity and effort."""
        return self._driver.sensors.joint_states()

    @property
    def time(self) -> float:
        """Simulated time, seconds."""
        return self._sim.time

    def wait(self, seconds: float) -> None:
        """Lets ``seconds`` of simulated time pass with the current commands."""
        self._sim.run_for(seconds)

    def capture(self, rng: np.random.Generator, mode: DepthMode = DepthMode.NEAR) -> DepthFrame:
        """A depth image from the head Kinect at the current state.

        Args:
            rng: Generator of the sensor noise.
            mode: The Kinect's range mode.
        """
        camera = self._cameras.get(mode)
        if camera is None:
            width, height = self._resolution[mode]
            camera = DepthCamera(self._sim.model, width, height, mode=mode)
            self._cameras[mode] = camera
        mujoco.mj_camlight(self._sim.model, self._sim.data)
        return camera.capture(self._sim.data, rng)

    def _timed(self, side: Side, path: ArrayLike, speed_scale: float) -> JointTrajectory:
        arm = self.arm(side)
        waypoints = np.array(path, dtype=float).reshape(-1, len(arm.joints))
        waypoints[0] = arm.joints.clip(arm.joint_positions())
        return JointTrajectory.through(waypoints, arm.joints.velocity_limits, speed_scale)

    def follow_path(self, side: Side, path: ArrayLike, speed_scale: float = 0.5) -> TrackingResult:
        """Times a joint path (shape (N, 7)) within the velocity limits and follows it."""
        return self.arm(side).follow(self._timed(side, path, speed_scale))

    def start_path(self, side: Side, path: ArrayLike, speed_scale: float = 0.5) -> float:
        """Starts following a joint path and returns at once; returns its duration, seconds."""
        trajectory = self._timed(side, path, speed_scale)
        self.arm(side).follow(trajectory, wait=False)
        return trajectory.duration

    def hold_arm(self, side: Side) -> None:
        """Stops the arm where it is."""
        arm = self.arm(side)
        here = arm.joints.clip(arm.joint_positions())
        arm.follow(JointTrajectory.through(here[None, :], arm.joints.velocity_limits), wait=False)
