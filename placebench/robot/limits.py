"""The PR2's limits: joint velocities, gripper, base speeds, and the arm's reach (all in one place).

From the PR2's kinematics (its URDF and manual).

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

#: Speed of the finger-tip gap, in m/s (declared with the limits above; the driver does not
#: enforce it: :data:`GRIPPER_COMMAND_RATE`).
GRIPPER_GAP_VELOCITY = 0.2
#: Fastest change of the gripper's commanded gap in position control (opening), in m/s. A step
#: to the target lets the model's servo overshoot by a quarter of the step; a ramp at the declared
#: gap velocity (0.2 m/s) lets lying cans roll off the slowly parting pads in this model (README,
#: "The release without overshoot"), so the command ramps at twice that.
GRIPPER_COMMAND_RATE = 0.4
#: The finger-tip gap range, in metres.
GRIPPER_GAP_RANGE = (0.0, 0.09)
#: Base speed limits used by the driver: linear in m/s, angular in rad/s.
BASE_MAX_LINEAR_SPEED = 0.5
BASE_MAX_ANGULAR_SPEED = 1.0

# -- reach: every distance the stages and the planners assume the arm can cover ----------------

#: Largest distance from the shoulder-pan origin the tool frame can reach, metres
#: (0.1 + 0.4 + 0.321 + 0.18 = 1.001 along the stretched arm, plus a margin).
IK_MAX_REACH = 1.02

#: Reach of the arm from the shoulder to beyond the fingertips, metres (bounds point speed).
ARM_REACH = 0.82

#: The shoulder's (x, y) on the base of the left arm (the right mirrors it), metres
#: (the shoulder-pan origin).
SHOULDER_OFFSET = (-0.05, 0.188)

#: Horizontal distance from the shoulder within which a place counts as in reach, metres.
ROOM_REACH = 0.7

#: Deepest a target may lie inside the surface's outline, metres (with the stand-off and the
#: shoulder's place on the base, about 0.75 m of horizontal reach).
ROOM_MAX_DEPTH = 0.25

#: Horizontal reach from the shoulder within which sites are offered, metres.
MAX_SITE_REACH = 0.8

#: The horizontal shoulder-to-site distance preferred among equally clear sites, metres.
PREFERRED_REACH = 0.6
