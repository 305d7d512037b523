"""The environments' action spaces, each turned into :class:`~placebench.env.targets.Targets`.

Three modes (:class:`ActionMode`), each a flat float vector:

``joint_targets`` (14): where the robot should be at the end of the step, absolute.

====== ====================================================================
0-6    holding arm's joint positions, rad
7      torso lift, m
8-9    head pan and tilt, rad
10-12  base goal pose in the odometry frame: x m, y m, yaw rad (its controller drives there)
13     gripper: > 0 opens at the end of the step (releases the object; the episode ends)
====== ====================================================================

``joint_deltas`` (14): the same layout, as changes of the current targets (the base's in its own
frame: forward, left, turn), bounded per step.

``ee_pose`` (13): the holding gripper's tool frame target in the odometry (world) frame,
position m (0-2) and rotation vector rad (3-5), solved by mink IK (:mod:`placebench.motion.ik`,
from the current arm position); then torso (6), head (7-8), base (9-11) and gripper (12) as in
``joint_targets``. A pose the IK cannot reach within tolerance moves the arm to its best solution.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from placebench.choices import parse_choice
from placebench.env.targets import Targets
from placebench.geometry.pose import PlanarPose, Pose
from placebench.robot.driver import RobotDriver
from placebench.robot.names import Side

#: Largest change per step of ``joint_deltas``: arm rad, torso m, head rad, base m, m, rad.
MAX_DELTA = (0.1, 0.01, 0.2, 0.05, 0.05, 0.1)
#: Bounds of the base pose in ``joint_targets`` and ``ee_pose``, m (the floor plan fits inside).
FLOOR = 20.0


class ActionMode(Enum):
    """How an environment's action commands the robot (see the module docstring)."""

    JOINT_TARGETS = "joint_targets"
    JOINT_DELTAS = "joint_deltas"
    EE_POSE = "ee_pose"

    @staticmethod
    def parse(value: str | ActionMode) -> ActionMode:
        """Parses a user-given name (listing the valid ones if unknown)."""
        return parse_choice(ActionMode, value, "action mode")


@dataclass(frozen=True)
class ActionBounds:
    """An action space's bounds.

    Attributes:
        low: Lower bounds, shape (A,).
        high: Upper bounds, shape (A,).
    """

    low: NDArray[np.float64]
    high: NDArray[np.float64]


def action_bounds(mode: ActionMode, driver: RobotDriver, side: Side) -> ActionBounds:
    """The bounds of ``mode``'s actions for this robot."""
    arm, torso, head = driver.arm(side).joints, driver.torso.joints, driver.head.joints
    base_lo, base_hi = [-FLOOR, -FLOOR, -math.pi], [FLOOR, FLOOR, math.pi]
    if mode is ActionMode.JOINT_TARGETS:
        lo = [*arm.lower, *torso.lower, *head.lower, *base_lo, -1.0]
        hi = [*arm.upper, *torso.upper, *head.upper, *base_hi, 1.0]
    elif mode is ActionMode.JOINT_DELTAS:
        a, t, h, bx, by, bw = MAX_DELTA
        hi = [*[a] * 7, t, h, h, bx, by, bw, 1.0]
        lo = [-v for v in hi]
    else:
        lo = [-FLOOR, -FLOOR, -0.5, -math.pi, -math.pi, -math.pi, *torso.lower, *head.lower, *base_lo, -1.0]
        hi = [FLOOR, FLOOR, 3.0, math.pi, math.pi, math.pi, *torso.upper, *head.upper, *base_hi, 1.0]
    return ActionBounds(np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64))


def to_targets(
    mode: ActionMode,
    action: NDArray[np.float64],
    current: Targets,
    solve_ik: Callable[[Pose], NDArray[np.float64]] | None = None,
) -> Targets:
    """The targets an action asks for.

    Args:
        mode: The action space.
        action: The action, clipped to its bounds.
        current: The targets the robot is aimed at now (``joint_deltas`` adds to them).
        solve_ik: For ``ee_pose``: a callable from a world tool pose to arm joints, shape (7,).
    """
    a = np.asarray(action, dtype=np.float64)
    if mode is ActionMode.JOINT_TARGETS:
        return Targets(a[:7].copy(), float(a[7]), a[8:10].copy(), PlanarPose(*a[10:13]), bool(a[13] > 0))
    if mode is ActionMode.JOINT_DELTAS:
        b = current.base
        c, s = math.cos(b.yaw), math.sin(b.yaw)
        base = PlanarPose(b.x + c * a[10] - s * a[11], b.y + s * a[10] + c * a[11], b.yaw + a[12])
        return Targets(
            current.arm + a[:7], current.torso + float(a[7]), current.head + a[8:10], base, bool(a[13] > 0)
        )
    assert solve_ik is not None, "ee_pose actions need an IK solver"
    tool = Pose.from_matrix(a[:3].copy(), Rotation.from_rotvec(a[3:6]).as_matrix())
    q = np.asarray(solve_ik(tool), dtype=np.float64)
    return Targets(q, float(a[6]), a[7:9].copy(), PlanarPose(*a[9:12]), bool(a[12] > 0))
