"""``bbox``: the faces of the minimum-volume oriented bounding box, largest first (the BBF baseline)."""

from __future__ import annotations

import numpy as np
import trimesh

from placebench.perception.object_model import ObjectModel
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm, make_pose


class BoundingBoxStablePose(StablePoseAlgorithm):
    """Bounding-box faces by area."""

    name = "bbox"

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """The box faces, largest first, that spare the gripper."""
        to_box, extents = trimesh.bounds.oriented_bounds(model.hull.vertices)
        axes = np.linalg.inv(to_box)[:3, :3]  # columns: the box axes in the tool frame
        faces = []
        for k in range(3):
            area = float(np.prod(np.delete(extents, k)))
            for sign in (1.0, -1.0):
                faces.append((area, sign * axes[:, k]))
        faces.sort(key=lambda f: -f[0])
        out = []
        for area, outward in faces:
            pose = make_pose(model.hull.vertices, -outward, model.com_area_weighted, area, tolerance=0.01)
            if pose is not None and gripper.spared_by(pose.normal, pose.offset):
                out.append(pose)
        return out
