"""Holding objects: physical (friction only) and assisted (a weld while the gripper is closed).

The assisted mode stands in for the Gazebo grasp plugin the thesis needed: an inactive weld between
a gripper palm and an object body is compiled into the scene, switched on when the closed fingers
touch that body, and switched off at release. Which body the pads touch is read from the
simulator's contacts; that is the simulation's business, never the pipeline's.
"""

from __future__ import annotations

from enum import Enum

import mujoco
import numpy as np

from placebench.choices import parse_choice
from placebench.robot.names import ArmNames, Side


class GraspMode(Enum):
    """How a closed gripper holds an object."""

    #: Friction between the finger pads and the object only.
    PHYSICAL = "physical"
    #: Friction plus a weld that holds the object while the gripper is closed on it.
    ASSISTED = "assisted"

    @staticmethod
    def parse(value: str | GraspMode) -> GraspMode:
        """Parses a mode name.

        Raises:
            InvalidChoiceError: If the name is not a mode.
        """
        return parse_choice(GraspMode, value, "grasp mode")


def grasp_weld_name(side: Side, body: str) -> str:
    """Name of the assisted-grasp weld between ``side``'s palm and ``body``."""
    return f"{side.prefix}grasp_weld__{body}"


def add_grasp_welds(spec: mujoco.MjSpec, body: str) -> None:
    """Adds inactive assisted-grasp welds between both palms and an object body.

    Args:
        spec: The scene spec, with the PR2 and the body already in it.
        body: Name of the object body that may be grasped.
    """
    for side in Side:
        eq = spec.add_equality()
        eq.name = grasp_weld_name(side, body)
        eq.type = mujoco.mjtEq.mjEQ_WELD
        eq.objtype = mujoco.mjtObj.mjOBJ_BODY
        eq.name1 = ArmNames.of(side).palm_body
        eq.name2 = body
        eq.active = False
        eq.solref = [0.01, 1.0]


def set_weld_to_current(model: mujoco.MjModel, data: mujoco.MjData, eq_id: int) -> None:
    """Sets a weld's reference relative pose to the bodies' current relative pose.

    MuJoCo's weld keeps body2's pose in body1's frame equal to ``eq_data[3:10]``
    ``(pos, quat)``, with the anchor ``eq_data[0:3]`` at body2's origin.
    """
    b1 = int(model.eq_obj1id[eq_id])
    b2 = int(model.eq_obj2id[eq_id])
    r1 = data.xmat[b1].reshape(3, 3)
    rel_pos = r1.T @ (data.xpos[b2] - data.xpos[b1])
    q1_inv = np.zeros(4)
    mujoco.mju_negQuat(q1_inv, data.xquat[b1])
    rel_quat = np.zeros(4)
    mujoco.mju_mulQuat(rel_quat, q1_inv, data.xquat[b2])
    model.eq_data[eq_id, 0:3] = 0.0
    model.eq_data[eq_id, 3:6] = rel_pos
    model.eq_data[eq_id, 6:10] = rel_quat
    model.eq_data[eq_id, 10] = 1.0
