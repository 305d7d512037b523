"""The gripper as three overlapping boxes (the thesis's Ill. 23), in the tool frame.

A stable pose is usable only if the support plane does not cut the gripper: the palm and both
fingers must lie on the object's side of the plane.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from placebench.robot.limits import GRIPPER_GAP_RANGE

#: Palm box in the tool frame: x range, half y, half z (metres), from the PR2 model.
PALM_X = (-0.15, -0.055)
PALM_HALF_Y = 0.05
PALM_HALF_Z = 0.024
#: Finger boxes: x range, thickness (y), half height (z), metres.
FINGER_X = (-0.055, 0.0225)
FINGER_THICKNESS = 0.02
FINGER_HALF_Z = 0.011


@dataclass(frozen=True)
class GripperModel:
    """Three boxes (palm, left finger, right finger) for a given finger gap.

    Attributes:
        boxes: Each box as ``(lower corner, upper corner)`` in the tool frame, shape (3, 2, 3).
    """

    boxes: NDArray[np.float64]

    def __post_init__(self) -> None:
        corners = [
            [box[i][0], box[j][1], box[k][2]]
            for box in self.boxes
            for i, j, k in itertools.product((0, 1), repeat=3)
        ]
        object.__setattr__(self, "_corners", np.array(corners, dtype=float).reshape(-1, 3))

    @staticmethod
    def for_gap(gap: float) -> GripperModel:
        """The PR2 gripper open to ``gap`` metres (the width of the held object)."""
        g = float(np.clip(gap, *GRIPPER_GAP_RANGE)) / 2.0
        palm = [[PALM_X[0], -PALM_HALF_Y, -PALM_HALF_Z], [PALM_X[1], PALM_HALF_Y, PALM_HALF_Z]]
        left = [[FINGER_X[0], g, -FINGER_HALF_Z], [FINGER_X[1], g + FINGER_THICKNESS, FINGER_HALF_Z]]
        right = [[FINGER_X[0], -g - FINGER_THICKNESS, -FINGER_HALF_Z], [FINGER_X[1], -g, FINGER_HALF_Z]]
        return GripperModel(np.array([palm, left, right], dtype=float))

    @staticmethod
    def none() -> GripperModel:
        """No gripper (robot-free tests): nothing to spare."""
        return GripperModel(np.zeros((0, 2, 3)))

    @property
    def gap(self) -> float:
        """The gap between the fingers, metres (0 without a gripper)."""
        if len(self.boxes) < 3:
            return 0.0
        return float(self.boxes[1][0][1] - self.boxes[2][1][1])

    def corners(self) -> NDArray[np.float64]:
        """Every box corner, shape (8 * boxes, 3)."""
        return self._corners  # type: ignore[attr-defined]

    def spared_by(self, normal: NDArray[np.float64], offset: float, clearance: float = 0.002) -> bool:
        """Whether every gripper corner lies on the object's side of the plane, with clearance.

        Args:
            normal: Unit plane normal pointing into the object (tool frame).
            offset: Plane offset: ``normal . p + offset = 0`` on the plane.
            clearance: Distance the gripper must keep from the surface, metres.
        """
        c = self.corners()
        # min(x) + offset is min(x + offset) exactly (rounding is monotonic): one addition.
        return bool(len(c) == 0 or float((c @ normal).min()) + offset >= clearance)
