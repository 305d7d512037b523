"""Names of the PR2 model's joints, frames and actuators (the PR2's own names)."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from placebench.exceptions import InvalidChoiceError


class Side(Enum):
    """Which of the PR2's two arms (and grippers)."""

    LEFT = "left"
    RIGHT = "right"

    @property
    def prefix(self) -> str:
        """The PR2 name prefix of this side, ``"l_"`` or ``"r_"``."""
        return "l_" if self is Side.LEFT else "r_"

    @property
    def other(self) -> Side:
        """The opposite side."""
        return Side.RIGHT if self is Side.LEFT else Side.LEFT

    @staticmethod
    def parse(value: str | Side) -> Side:
        """Parses ``"left"``/``"right"`` (or ``"l"``/``"r"``) into a :class:`Side`.

        Raises:
            InvalidChoiceError: If the value names no side.
        """
        if isinstance(value, Side):
            return value
        key = str(value).strip().lower()
        for side in Side:
            if key in (side.value, side.prefix.rstrip("_")):
                return side
        raise InvalidChoiceError("side", value, [s.value for s in Side])


ARM_JOINT_SUFFIXES: tuple[str, ...] = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "upper_arm_roll_joint",
    "elbow_flex_joint",
    "forearm_roll_joint",
    "wrist_flex_joint",
    "wrist_roll_joint",
)

BASE_JOINTS: tuple[str, str, str] = ("base_x_joint", "base_y_joint", "base_yaw_joint")
BASE_BODY = "base_footprint"
TORSO_JOINT = "torso_lift_joint"
TORSO_BODY = "torso_lift_link"
HEAD_PAN_JOINT = "head_pan_joint"
HEAD_TILT_JOINT = "head_tilt_joint"
HEAD_PAN_BODY = "head_pan_link"
HEAD_TILT_BODY = "head_tilt_link"
#: The head Kinect's RGB optical frame: a camera (MuJoCo convention) and a site (ROS convention).
HEAD_CAMERA = "head_mount_kinect_rgb_optical_frame"
HOME_KEYFRAME = "home"


@dataclass(frozen=True)
class ArmNames:
    """Every model name belonging to one arm and its gripper.

    Attributes:
        side: The arm's side.
        joints: The seven arm joints, shoulder to wrist.
        tool_frame: Site at the centre between the finger-tip pads.
        palm_body: The gripper palm body (welded to the wrist roll link).
        finger_joints: The two finger slide joints (left finger, right finger).
        finger_bodies: The two finger bodies.
        pad_geoms: The two finger-tip pad collision geoms.
        touch_sensors: The two pad touch sensors.
        gripper_tendon: The tendon whose length is the finger-tip gap.
        gripper_actuator: The gripper's actuator.
    """

    side: Side
    joints: tuple[str, ...]
    tool_frame: str
    palm_body: str
    finger_joints: tuple[str, str]
    finger_bodies: tuple[str, str]
    pad_geoms: tuple[str, str]
    touch_sensors: tuple[str, str]
    gripper_tendon: str
    gripper_actuator: str

    @staticmethod
    def of(side: Side) -> ArmNames:
        """Returns the names for ``side``."""
        p = side.prefix
        return ArmNames(
            side=side,
            joints=tuple(p + s for s in ARM_JOINT_SUFFIXES),
            tool_frame=f"{p}gripper_tool_frame",
            palm_body=f"{p}gripper_palm_link",
            finger_joints=(f"{p}gripper_l_finger_joint", f"{p}gripper_r_finger_joint"),
            finger_bodies=(f"{p}gripper_l_finger_link", f"{p}gripper_r_finger_link"),
            pad_geoms=(f"{p}gripper_l_finger_tip_pad", f"{p}gripper_r_finger_tip_pad"),
            touch_sensors=(f"{p}gripper_l_finger_tip_touch", f"{p}gripper_r_finger_tip_touch"),
            gripper_tendon=f"{p}gripper_joint",
            gripper_actuator=f"{p}gripper_joint",
        )
