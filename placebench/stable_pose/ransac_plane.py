"""``ransac-plane``: the largest plane RANSAC finds in the points (the UOP-Net RPF baseline).

Planes are extracted in turn (each one's inliers removed), largest first; each becomes a support
plane oriented toward the centre of mass and pushed against the points, and the ones that spare
the gripper are returned in size order. No centre-of-mass test: that is what the baseline lacks.
"""

from __future__ import annotations

import numpy as np

from placebench.geometry.errors import DegenerateGeometryError
from placebench.geometry.ransac import ransac_plane
from placebench.perception.object_model import ObjectModel
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm, make_pose


class RansacPlaneStablePose(StablePoseAlgorithm):
    """Largest RANSAC plane first."""

    name = "ransac-plane"

    def __init__(self, threshold: float = 0.004, planes: int = 6, seed: int = 0) -> None:
        self.threshold = threshold
        self.planes = planes
        self.seed = seed

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """The planes, largest first, that spare the gripper."""
        rng = np.random.default_rng(self.seed)
        points = model.points
        remaining = points
        com = model.com_area_weighted
        out = []
        for _ in range(self.planes):
            if len(remaining) < 10:
                break
            try:
                fit = ransac_plane(remaining, rng, threshold=self.threshold, iterations=300, min_inliers=10)
            except DegenerateGeometryError:
                break
            inward = fit.plane.normal if float(fit.plane.distances(com[None])[0]) > 0 else -fit.plane.normal
            pose = make_pose(points, inward, com, float(len(fit.inliers)))
            if pose is not None and gripper.spared_by(pose.normal, pose.offset):
                out.append(pose)
            remaining = np.delete(remaining, fit.inliers, axis=0)
        return out
