"""``oracle``: the object's ground-truth stable poses (the upper bound; reads ground truth).

It needs the truth bound before use (:meth:`OracleStablePose.bind`): the object's true pose in the
tool frame, its true centre of mass and its physics ground-truth stable poses. Only the judge's side of a
benchmark binds it; it is labelled ``oracle`` wherever results are reported.

What it knows is which way the object rests (the true support normals, most probable first);
each plane is pushed against the robot's own model of the object (its hull), the geometry Module
5 sets down and checks the descent with. A scan is a few millimetres larger than the object, so
planes against the true mesh cut the model, and the placer refused every candidate (README, the
oracle in the robot).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebench.geometry.pose import Pose
from placebench.perception.object_model import ObjectModel
from placebench.scene.ground_truth import StablePoseTruth
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm, StablePoseError, make_pose


@dataclass(frozen=True)
class OracleTruth:
    """What the oracle knows.

    Attributes:
        object_in_tool: The object's true pose in the tool frame.
        com: The true centre of mass, object frame.
        poses: Ground-truth stable poses.
    """

    object_in_tool: Pose
    com: np.ndarray
    poses: tuple[StablePoseTruth, ...]


class OracleStablePose(StablePoseAlgorithm):
    """Ground-truth stable poses, most probable first (an upper bound, reads ground truth)."""

    name = "oracle"

    def __init__(self) -> None:
        self._truth: OracleTruth | None = None

    def bind(self, truth: OracleTruth) -> None:
        """Gives the oracle the ground truth of the current trial."""
        self._truth = truth

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """The true stable poses that spare the gripper, most probable first."""
        if self._truth is None:
            raise StablePoseError("the oracle has no ground truth bound (call bind() first)")
        t = self._truth
        # The true orientations, each plane pushed against the robot's own model (its hull), as
        # Module 5 will set it down: against the true mesh, 4-6 mm smaller than a scan, the
        # placer's descent check saw the model cut the surface (README, the oracle in the robot).
        verts = np.asarray(model.hull.vertices)
        com = t.object_in_tool.transform_points(t.com)
        rot = t.object_in_tool.rotation
        out = []
        for p in sorted(t.poses, key=lambda p: -p.probability):
            pose = make_pose(verts, rot @ (-p.support_normal), com, p.probability)
            if pose is not None and gripper.spared_by(pose.normal, pose.offset):
                out.append(pose)
        return out
