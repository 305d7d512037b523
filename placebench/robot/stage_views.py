"""The narrow views of the PR2's parts that stages get through the robot interface.

A real PR2's software commands its base, torso, head, arms and grippers and reads their states;
it has no simulator ids or handles. Each view here holds the driver's part in a private slot and
offers only that: arm commands, joint limits and the tool pose; gripper open, close, gap and pad
forces; head pointing; base pose and goals; torso height. No public attribute, method result or
closure of a view leads to an ``MjModel``, an ``MjData``, a body, geom, joint or actuator id, or
the scene's truth (``tests/test_pipeline.py`` walks them to check).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.geometry.pose import PlanarPose, Pose
from placebench.robot.arm import Arm, TrackingResult
from placebench.robot.base import Base, BaseMotionResult
from placebench.robot.gripper import DEFAULT_GRIP_FORCE, Gripper, GripperState
from placebench.robot.head import Head, LookResult
from placebench.robot.joint_group import JointGroup
from placebench.robot.limits import GRIPPER_GAP_RANGE
from placebench.robot.names import Side
from placebench.robot.torso import Torso, TorsoMotionResult
from placebench.robot.trajectory import JointTrajectory


@dataclass(frozen=True)
class JointLimits:
    """Names and limits of a group of joints (what the robot's own model says).

    Attributes:
        names: The joints' names.
        lower: Lower position limits, shape (J,) (-inf: continuous).
        upper: Upper position limits, shape (J,) (inf: continuous).
        velocity_limits: Speed limits, shape (J,), rad/s or m/s.
    """

    names: tuple[str, ...]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    velocity_limits: NDArray[np.float64]

    @staticmethod
    def of(group: JointGroup) -> JointLimits:
        """The limits of a driver's joint group."""
        return JointLimits(group.names, group.lower.copy(), group.upper.copy(), group.velocity_limits.copy())

    def __len__(self) -> int:
        return len(self.names)

    def clip(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Clips positions into the joint limits (continuous joints are left as they are)."""
        return np.clip(q, self.lower, self.upper)

    def within_limits(self, q: NDArray[np.float64], margin: float = 1e-9) -> bool:
        """Whether ``q`` respects every joint limit."""
        return bool(np.all(q >= self.lower - margin) and np.all(q <= self.upper + margin))


class ArmView:
    """One arm: joint states and limits, the tool pose, trajectory commands."""

    __slots__ = ("_arm", "joints", "side")

    def __init__(self, arm: Arm) -> None:
        self._arm = arm
        #: Which arm.
        self.side: Side = arm.side
        #: Its joints' names and limits.
        self.joints = JointLimits.of(arm.joints)

    def joint_positions(self) -> NDArray[np.float64]:
        """The arm's joint positions, shape (7,), radians."""
        return self._arm.joint_positions()

    def tool_pose(self) -> Pose:
        """The tool frame's pose (between the finger-tip pads), world (odometry) frame."""
        return self._arm.tool_pose()

    def follow(self, trajectory: JointTrajectory, wait: bool = True) -> TrackingResult:
        """Follows a timed joint trajectory (``wait=False``: starts it and returns)."""
        return self._arm.follow(trajectory, wait=wait)

    def move_to(self, q: ArrayLike, speed_scale: float = 0.5, wait: bool = True) -> TrackingResult:
        """Moves to joint positions ``q`` within the velocity limits."""
        return self._arm.move_to(q, speed_scale=speed_scale, wait=wait)


class GripperView:
    """One gripper: open, close, the finger gap and the pads' normal forces."""

    __slots__ = ("_gripper", "side")

    def __init__(self, gripper: Gripper) -> None:
        self._gripper = gripper
        #: Which gripper.
        self.side: Side = gripper.side

    def gap(self) -> float:
        """The finger-tip gap, metres."""
        return self._gripper.gap()

    def pad_forces(self) -> tuple[float, float]:
        """Normal force on the (left, right) finger pad, newtons."""
        return self._gripper.pad_forces()

    def state(self) -> GripperState:
        """Gap, pad forces and whether both pads touch something."""
        return self._gripper.state()

    def open(
        self, gap: float = GRIPPER_GAP_RANGE[1], timeout: float = 2.0, wait: bool = True
    ) -> GripperState:
        """Opens the fingers to ``gap`` metres (fully by default)."""
        return self._gripper.open(gap, timeout=timeout, wait=wait)

    def close(
        self, force: float = DEFAULT_GRIP_FORCE, timeout: float = 2.0, wait: bool = True
    ) -> GripperState:
        """Closes the fingers until they stop, squeezing with ``force`` newtons."""
        return self._gripper.close(force=force, timeout=timeout, wait=wait)


class HeadView:
    """The pan/tilt head carrying the Kinect."""

    __slots__ = ("_head",)

    def __init__(self, head: Head) -> None:
        self._head = head

    def angles(self) -> tuple[float, float]:
        """Pan and tilt, radians."""
        return self._head.angles()

    def move_to(self, pan: float, tilt: float, timeout: float = 3.0, wait: bool = True) -> bool:
        """Turns to ``pan``, ``tilt`` radians; returns whether it got there."""
        return self._head.move_to(pan, tilt, timeout=timeout, wait=wait)

    def look_at(self, point: ArrayLike, timeout: float = 3.0, wait: bool = True) -> LookResult:
        """Points the Kinect's optical axis at a world point."""
        return self._head.look_at(point, timeout=timeout, wait=wait)


class BaseView:
    """The omnidirectional base: its odometry pose and goals."""

    __slots__ = ("_base",)

    def __init__(self, base: Base) -> None:
        self._base = base

    def pose(self) -> PlanarPose:
        """The base's pose (odometry)."""
        return self._base.pose()

    def go_to(self, goal: PlanarPose, timeout: float | None = None, wait: bool = True) -> BaseMotionResult:
        """Drives to ``goal``."""
        return self._base.go_to(goal, timeout=timeout, wait=wait)

    def stop(self) -> None:
        """Stops where it is."""
        self._base.stop()


class TorsoView:
    """The torso lift."""

    __slots__ = ("_torso",)

    def __init__(self, torso: Torso) -> None:
        self._torso = torso

    def height(self) -> float:
        """The lift's height, metres."""
        return self._torso.height()

    def move_to(self, height: float, timeout: float | None = None, wait: bool = True) -> TorsoMotionResult:
        """Moves the lift to ``height`` metres."""
        return self._torso.move_to(height, timeout=timeout, wait=wait)
