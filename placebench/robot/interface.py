"""The narrow robot interface every pipeline stage works through.

A stage gets a :class:`RobotInterface`, never the :class:`~placebench.sim.simulation.Simulation`:
it can command the base, torso, head, arms and grippers (through the narrow views of
:mod:`placebench.robot.stage_views`), read joint states, the gripper pads' forces and the head
camera's depth images (no labels), wait, and read the clock. It holds the simulator only
in private slots, and no public attribute of it (or of the parts it hands out) leads to the
simulator's model or data, so a stage cannot read the object's, a table's or the clutter's true
pose through it (``tests/test_pipeline.py`` walks the attribute graph to prove it).
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from placebench.robot.arm import TrackingResult
from placebench.robot.capture_log import CaptureLog, LoggedCapture
from placebench.robot.capture_noise import CaptureNoise
from placebench.robot.depth_render import DepthBackend, RenderSession
from placebench.robot.driver import RobotDriver
from placebench.robot.kinect import DepthCamera, DepthFrame, DepthMode
from placebench.robot.names import Side
from placebench.robot.sensors import JointStates
from placebench.robot.stage_views import ArmView, BaseView, GripperView, HeadView, TorsoView
from placebench.robot.trajectory import SPEED_RAMP, JointTrajectory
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
        noise: The captures' noise streams (default: a fixed seed).
        log: The judge's capture log (kept private; None: nothing is logged).
        depth_backend: How the head Kinect's depth is computed (``render`` or ``raycast``).
    """

    __slots__ = ("_cameras", "_driver", "_log", "_noise", "_resolution", "_session", "_sim", "depth_backend")

    def __init__(
        self,
        sim: Simulation,
        driver: RobotDriver,
        resolution: dict[DepthMode, tuple[int, int]] | None = None,
        noise: CaptureNoise | None = None,
        log: CaptureLog | None = None,
        depth_backend: DepthBackend = DepthBackend.RAYCAST,
    ) -> None:
        self.depth_backend = depth_backend
        self._session: RenderSession | None = None
        self._sim = sim
        self._driver = driver
        self._resolution = dict(DEFAULT_RESOLUTION if resolution is None else resolution)
        self._cameras: dict[DepthMode, DepthCamera] = {}
        self._noise = noise if noise is not None else CaptureNoise()
        self._log = log

    @property
    def base(self) -> BaseView:
        """The omnidirectional base (odometry is its pose)."""
        return BaseView(self._driver.base)

    @property
    def torso(self) -> TorsoView:
        """The torso lift."""
        return TorsoView(self._driver.torso)

    @property
    def head(self) -> HeadView:
        """The pan/tilt head."""
        return HeadView(self._driver.head)

    def arm(self, side: Side | str) -> ArmView:
        """The arm on ``side``."""
        return ArmView(self._driver.arm(side))

    def gripper(self, side: Side | str) -> GripperView:
        """The gripper on ``side`` (its state includes the pads' forces)."""
        return GripperView(self._driver.gripper(side))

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

    def begin_stage(self, stage: str) -> None:
        """Names the stage whose captures follow (their noise streams are keyed by it)."""
        self._noise.begin(stage)

    def capture(self, mode: DepthMode = DepthMode.NEAR) -> DepthFrame:
        """A depth image from the head Kinect at the current state.

        Its noise comes from this capture's own stream (:mod:`placebench.robot.capture_noise`).

        Args:
            mode: The Kinect's range mode.
        """
        rng = self._noise.next()
        camera = self._cameras.get(mode)
        if camera is None:
            width, height = self._resolution[mode]
            if self._session is None and self.depth_backend is DepthBackend.RENDER:
                self._session = RenderSession(self._sim.model)  # one GL context for both modes
            camera = DepthCamera(
                self._sim.model, width, height, mode=mode, backend=self.depth_backend, session=self._session
            )
            self._cameras[mode] = camera
        mujoco.mj_camlight(self._sim.model, self._sim.data)
        if self._log is None or mode is not DepthMode.NEAR:
            return camera.capture(self._sim.data, rng)
        frame, labels = camera.capture_labelled(self._sim.data, rng)  # the judge's labels, privately
        pts, pix = frame.world_points()
        poses = {s: self._driver.arm(s).tool_pose() for s in Side}
        self._log.record(LoggedCapture(pts, labels.reshape(-1)[pix], poses))
        return frame

    def _timed(self, side: Side, path: ArrayLike, speed_scale: float) -> JointTrajectory:
        arm = self._driver.arm(side)
        waypoints = np.array(path, dtype=float).reshape(-1, len(arm.joints))
        waypoints[0] = arm.joints.clip(arm.joint_positions())
        return JointTrajectory.through(waypoints, arm.joints.velocity_limits, speed_scale, ramp=SPEED_RAMP)

    def follow_path(
        self,
        side: Side,
        path: ArrayLike,
        speed_scale: float = 0.5,
        until: Callable[[], bool] | None = None,
    ) -> TrackingResult:
        """Times a joint path (shape (N, 7)) within the velocity limits and follows it.

        The path starts from rest and ends at rest, coming up to speed and back down over
        :data:`~placebench.robot.trajectory.SPEED_RAMP` seconds. Where ``until`` (read after every
        control tick) becomes true first, the arm stops where it is (``stopped``).
        """
        result = self._driver.arm(side).follow(self._timed(side, path, speed_scale), until=until)
        if result.stopped:
            self.hold_arm(side)
        return result

    def start_path(self, side: Side, path: ArrayLike, speed_scale: float = 0.5) -> float:
        """Starts following a joint path and returns at once; returns its duration, seconds."""
        trajectory = self._timed(side, path, speed_scale)
        self._driver.arm(side).follow(trajectory, wait=False)
        return trajectory.duration

    def hold_arm(self, side: Side) -> None:
        """Stops the arm where it is."""
        arm = self._driver.arm(side)
        here = arm.joints.clip(arm.joint_positions())
        arm.follow(JointTrajectory.through(here[None, :], arm.joints.velocity_limits), wait=False)
