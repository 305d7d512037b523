"""The README's example of a third-party stable-pose algorithm."""

from __future__ import annotations

import numpy as np

from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm, com_inside, make_pose


class LowestCom(StablePoseAlgorithm):
    """Hull faces ordered by the height of the centre of mass above them."""

    name = "lowest-com"

    def compute(self, model, gripper: GripperModel) -> list[StablePose]:  # type: ignore[no-untyped-def]
        com, verts = model.com_area_weighted, model.hull.vertices
        out = []
        for n in np.unique(np.round(model.hull.normals, 6), axis=0):
            pose = make_pose(verts, -n, com, score=0.0)
            if pose and com_inside(pose) and gripper.spared_by(pose.normal, pose.offset):
                height = float(pose.normal @ com + pose.offset)
                out.append(
                    StablePose(pose.normal, pose.offset, pose.polygon, com, -height, pose.support_in_tool)
                )
        return sorted(out, key=lambda p: -p.score)
