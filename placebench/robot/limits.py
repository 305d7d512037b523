"""Joint velocity and effort limits of the PR2 (from ../shared/pr2_kinematics.md).

MJCF has no field for joint velocity limits, so the driver and the planners read them here.
Units: rad/s for revolute joints, m/s for prismatic ones.
"""

from __future__ import annotations

from types import MappingProxyType

from placebench.robot.names import ARM_JOINT_SUFFIXES, HEAD_PAN_JOINT, HEAD_TILT_JOINT, TORSO_JOINT

_ARM_VELOCITY = dict(zip(ARM_JOINT_SUFFIXES, (2.088, 2.082, 3.27, 3.3, 3.6, 3.078, 3.6), strict=True))

#: Joint velocity limits by joint name.
VELOCITY_LIMITS = MappingProxyType(
    {
        TORSO_JOINT: 0.013,
        HEAD_PAN_JOINT: 6.0,
        HEAD_TILT_JOINT: 5.0,
        **{f"{p}{s}": v for p in ("l_", "r_") for s, v in _ARM_VELOCITY.items()},
    }
)

#: Speed of the finger-tip gap, in m/s.
GRIPPER_GAP_VELOCITY = 0.2
#: The finger-tip gap range, in metres.
GRIPPER_GAP_RANGE = (0.0, 0.09)
#: Base speed limits used by the driver: linear in m/s, angular in rad/s.
BASE_MAX_LINEAR_SPEED = 0.5
BASE_MAX_ANGULAR_SPEED = 1.0
