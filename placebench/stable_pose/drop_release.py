"""Stable poses released from just above the surface where the fingers would touch it.

The thesis keeps only the faces whose support plane spares the gripper (Algorithm 6). An object
held by its rim (a plate, a shallow bowl) or pinched across its thickness (a flat pack) then has
no face at all: every resting face puts a finger between the object and the table. A real robot
lets such an object go a finger's thickness above the surface and it drops onto that face.

``thesis-drop`` is the thesis's Algorithms 2-7 with one change: a face the fingers cut by at most
:data:`MAX_DROP` is feasible too, so the patches are ranked largest first whether the gripper
spares them or not (a plate's bottom before its rim's sliver). The placer releases a face whose
plane the gripper's boxes cut with its drop clearance above the surface
(:func:`placebench.placing.candidates.release_lift`, ``PlaceConfig.drop_clearance``, plus half the
fingers' opening where they open toward the surface), and the object drops that far.

``thesis-else-drop`` takes the drop only as a last resort: the thesis's faces where it has any
(the same poses, so the same trials), and ``thesis-drop``'s only where every face puts a finger
through the table, where the thesis has none and the trial would end ``no_stable_pose``. Measured
in the robot, ``thesis-drop`` everywhere loses more trials to drops than it gains (README,
placing-quality figures); taken only where the thesis gives up, a drop can only gain.
"""

from __future__ import annotations

import numpy as np

from placebench.perception.object_model import ObjectModel
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose
from placebench.stable_pose.thesis import RELAXATION, ThesisStablePose

#: Deepest cut of the gripper into a support plane that is released as a drop, metres: a
#: finger's thickness (2 cm) and its clearance.
MAX_DROP = 0.03


class AllowedCut(GripperModel):
    """The gripper, letting a support plane cut it by up to ``allowance`` metres."""

    def __init__(self, boxes: np.ndarray, allowance: float) -> None:
        super().__init__(boxes)
        object.__setattr__(self, "allowance", allowance)

    def spared_by(self, normal: np.ndarray, offset: float, clearance: float = 0.002) -> bool:
        """Whether the plane stays within ``allowance`` of sparing the gripper (see the base)."""
        return super().spared_by(normal, offset, clearance - self.allowance)  # type: ignore[attr-defined]


def cut_depth(gripper: GripperModel, pose: StablePose) -> float:
    """How far the gripper reaches below the pose's support plane, metres (0 if it spares it)."""
    corners = gripper.corners()
    if len(corners) == 0:
        return 0.0
    return max(0.0, -float(np.min(corners @ pose.normal + pose.offset)))


class DropReleaseStablePose(ThesisStablePose):
    """The thesis's patches, then faces released as a short drop where the fingers would touch."""

    name = "thesis-drop"

    def __init__(self, relaxation: float = RELAXATION, max_drop: float = MAX_DROP, seed: int = 0) -> None:
        super().__init__(relaxation, seed)
        self.max_drop = max_drop

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """The thesis's feasible patches, largest first, with faces the fingers cut a little."""
        if len(gripper.corners()) == 0:
            return self.candidates(model, gripper)
        return self.candidates(model, AllowedCut(gripper.boxes, self.max_drop))


class DropAsLastResort(DropReleaseStablePose):
    """The thesis's feasible patches; where there are none, faces released as a short drop."""

    name = "thesis-else-drop"

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """The thesis's poses, or where it has none, ``thesis-drop``'s (see the module docstring)."""
        return self.candidates(model, gripper) or super().compute(model, gripper)
