"""``quasi-static``: trimesh's ``compute_stable_poses`` on the model's hull, with the gripper check.

Goldberg-style quasi-static probabilities of each resting face; the most probable feasible pose
first. It is the convex-hull baseline of the UOP-Net benchmark. trimesh's routine does not
terminate when the centre of mass lies outside the hull, so that case returns no candidate.
"""

from __future__ import annotations

import numpy as np
import trimesh

from placebench.perception.object_model import ObjectModel
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm, make_pose


class QuasiStaticStablePose(StablePoseAlgorithm):
    """trimesh's ``compute_stable_poses`` (quasi-static face probabilities)."""

    name = "quasi-static"

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """The stable faces by probability that spare the gripper."""
        com = model.com_area_weighted
        if not model.hull.contains(com, tol=-1e-9):
            return []  # trimesh would loop for ever
        mesh = trimesh.Trimesh(model.hull.vertices, model.hull.triangles, process=True)
        transforms, probs = trimesh.poses.compute_stable_poses(
            mesh, center_mass=com, sigma=0.0, n_samples=1, threshold=0.0
        )
        out = []
        for transform, prob in zip(transforms, probs, strict=True):
            normal = np.asarray(transform)[:3, :3].T @ np.array([0.0, 0.0, 1.0])  # into the object
            pose = make_pose(model.hull.vertices, normal, com, float(prob))
            if pose is not None and gripper.spared_by(pose.normal, pose.offset):
                out.append(pose)
        return out
