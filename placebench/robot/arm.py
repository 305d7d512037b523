"""A 7-DOF PR2 arm: follow joint trajectories, report the tool pose."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.constants import DRIVER, DriverTolerance
from placebench.exceptions import InvalidTrajectoryError
from placebench.geometry.pose import Pose
from placebench.robot.joint_group import JointGroup
from placebench.robot.names import ArmNames, Side
from placebench.robot.trajectory import SPEED_RAMP, JointTrajectory
from placebench.sim.controller import Controller
from placebench.sim.mjcf import element_id
from placebench.sim.simulation import Simulation


@dataclass(frozen=True)
class TrackingResult:
    """Outcome of following a trajectory.

    Attributes:
        reached: Whether the arm ended within tolerance of the last waypoint.
        max_tracking_error: Largest joint error against the reference during the motion, rad.
        final_error: Largest joint error against the last waypoint at the end, rad.
        duration: Simulated seconds the motion took.
        stopped: Whether the motion was stopped early by its ``until`` condition.
    """

    reached: bool
    max_tracking_error: float
    final_error: float
    duration: float
    stopped: bool = False

    def ended_within(self, tolerance: float) -> bool:
        """Whether the arm reached the last waypoint or came to rest within ``tolerance`` rad of it."""
        return self.reached or self.final_error <= tolerance


class ArmTrajectoryController(Controller):
    """Feeds a trajectory's interpolated positions, led by its velocity, to the arm's position servos."""

    def __init__(self, joints: JointGroup) -> None:
        self._joints = joints
        self._trajectory: JointTrajectory | None = None
        self._t0 = 0.0
        self.max_error = 0.0
        self._last_command: NDArray[np.float64] | None = None

    def start(self, trajectory: JointTrajectory, t0: float) -> None:
        """Begins following ``trajectory`` at simulated time ``t0``."""
        self._trajectory = trajectory
        self._t0 = t0
        self.max_error = 0.0
        self._last_command = None

    @property
    def active(self) -> bool:
        """Whether a trajectory is being followed."""
        return self._trajectory is not None

    def reference(self, t: float) -> NDArray[np.float64] | None:
        """The reference positions at simulated time ``t``, or None if idle."""
        if self._trajectory is None:
            return None
        return self._trajectory.sample(t - self._t0)

    def update(self, sim: Simulation) -> None:
        """Commands the reference at the end of this control period.

        The tracking error is measured against the previous command, which is the reference at
        the current time.
        """
        if self._trajectory is None:
            return
        d = sim.data
        if self._last_command is not None:
            err = float(np.abs(d.qpos[self._joints.qpos_index] - self._last_command).max())
            if err > self.max_error:
                self.max_error = err
        t = sim.time + sim.control_period - self._t0
        reference, velocity = self._trajectory.state(t)
        d.ctrl[self._joints.ctrl_index] = reference + self._joints.velocity_lead * velocity
        self._last_command = reference


class Arm:
    """One arm part of the driver.

    Args:
        sim: The simulation.
        side: Which arm.
        tolerance: When a waypoint counts as reached.
    """

    def __init__(self, sim: Simulation, side: Side, tolerance: DriverTolerance = DRIVER) -> None:
        self._sim = sim
        self._tol = tolerance
        self.side = side
        self.names = ArmNames.of(side)
        self.joints = JointGroup(sim.model, self.names.joints)
        self._tool_site = element_id(sim.model, mujoco.mjtObj.mjOBJ_SITE, self.names.tool_frame)
        self.controller = ArmTrajectoryController(self.joints)
        sim.add_controller(self.controller)

    def joint_positions(self) -> NDArray[np.float64]:
        """Current arm joint positions, shape (7,), in radians."""
        return self.joints.positions(self._sim.data)

    def tool_pose(self) -> Pose:
        """World pose of the gripper tool frame (kinematics of the last step)."""
        d = self._sim.data
        return Pose.from_matrix(d.site_xpos[self._tool_site], d.site_xmat[self._tool_site])

    def follow(
        self,
        trajectory: JointTrajectory,
        timeout: float | None = None,
        wait: bool = True,
        until: Callable[[], bool] | None = None,
    ) -> TrackingResult:
        """Follows a joint trajectory that starts at the arm's current position.

        Args:
            trajectory: Trajectory over the 7 arm joints, shape (N, 7).
            timeout: Simulated seconds allowed; by default the duration plus 2 s. The wait
                ends sooner once the arm is within tolerance of the last waypoint, or has come
                to rest short of it (``reached`` is then False).
            wait: If False, starts the motion and returns at once.
            until: Checked after every control tick of the wait (it must only read): once true,
                the wait ends there (``stopped``), the arm still moving; stop it with a hold.

        Raises:
            InvalidTrajectoryError: If the trajectory has the wrong width or leaves joint limits.
        """
        if trajectory.num_joints != len(self.joints):
            raise InvalidTrajectoryError(
                f"{self.side.value} arm trajectory must have {len(self.joints)} joints, "
                f"got {trajectory.num_joints}"
            )
        bad = [i for i, q in enumerate(trajectory.positions) if not self.joints.within_limits(q)]
        if bad:
            raise InvalidTrajectoryError(
                f"waypoints {bad[:5]} leave the joint limits "
                f"lower={self.joints.lower.round(4).tolist()} upper={self.joints.upper.round(4).tolist()}"
            )
        t0 = self._sim.time
        self.controller.start(trajectory, t0)
        goal = trajectory.positions[-1]
        limit = trajectory.duration + 2.0 if timeout is None else timeout

        def reached() -> bool:
            if self._sim.time - t0 < trajectory.duration:
                return False
            err = np.abs(self.joint_positions() - goal)
            return bool(np.all(err < self._tol.joint_position))

        window: deque[tuple[float, NDArray[np.float64]]] = deque()  # (time, q) since the end

        def done() -> bool:
            # Reached, or at rest short of the goal (a held load sags the wrist): waiting on
            # would change nothing but the clock. At rest: over the last ``rest_window`` seconds
            # no joint moved more than ``rest_motion``.
            if reached():
                return True
            now = self._sim.time
            if now - t0 < trajectory.duration:
                return False
            q = self.joint_positions()
            window.append((now, q))
            while now - window[0][0] > self._tol.rest_window + 1e-9:
                window.popleft()
            if now - window[0][0] < self._tol.rest_window - 1e-9:
                return False
            span = np.ptp(np.stack([w[1] for w in window]), axis=0)
            return bool(np.all(span < self._tol.rest_motion))

        stopped = False

        def done_or_stopped() -> bool:
            nonlocal stopped
            stopped = until is not None and until()
            return stopped or done()

        if wait:
            self._sim.run_until(done if until is None else done_or_stopped, limit)
        final = float(np.max(np.abs(self.joint_positions() - goal)))
        return TrackingResult(reached(), self.controller.max_error, final, self._sim.time - t0, stopped)

    def move_to(self, q: ArrayLike, speed_scale: float = 0.5, wait: bool = True) -> TrackingResult:
        """Moves in a straight joint-space line to ``q`` at a fraction of the velocity limits.

        The move comes up to speed from rest and back down over :data:`SPEED_RAMP` seconds.
        """
        target = np.asarray(q, dtype=float).reshape(-1)
        # The measured position may sit a hair past a limit (soft limits under load): start from
        # its projection into the limits.
        start = self.joints.clip(self.joint_positions())
        traj = JointTrajectory.through(
            np.stack([start, target]), self.joints.velocity_limits, speed_scale, ramp=SPEED_RAMP
        )
        return self.follow(traj, wait=wait)
