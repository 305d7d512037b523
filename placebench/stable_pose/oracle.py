"""``oracle``: the object's ground-truth stable poses (the upper bound; reads ground truth).

It needs the truth bound before use (:meth:`OracleStablePose.bind`): the object's true mesh, its
true pose in the tool frame, its true centre of mass and its physics ground-truth stable poses.
Only the judge's side of a benchmark binds it; it is labelled ``oracle`` wherever results are
reported.

What it knows is which way the object rests: the true support normals, most probable first, of
the faces whose true plane spares the gripper. Each plane it returns is pushed against the
robot's own model of the object (its hull), the geometry Module 5 sets down and checks the
descent with. A scan is a few millimetres larger than the object, so planes against the true
mesh cut the model, and the placer refused every candidate (README, the oracle in the robot).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from placebench.geometry.pose import Pose
from placebench.perception.object_model import ObjectModel
from placebench.scene.ground_truth import StablePoseTruth
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm, StablePoseError, make_pose


@dataclass(frozen=True)
class OracleTruth:
    """What the oracle knows.

    Attributes:
        mesh: The true mesh, object frame.
        object_in_tool: The object's true pose in the tool frame.
        com: The true centre of mass, object frame.
        poses: Ground-truth stable poses.
    """

    mesh: trimesh.Trimesh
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
        # Faces chosen on the true mesh (the table meets the real object), set down on the
        # robot's model (the module's docstring says why).
        true_verts = t.object_in_tool.transform_points(np.asarray(t.mesh.vertices))
        seen = np.asarray(model.hull.vertices)
        com = t.object_in_tool.transform_points(t.com)
        rot = t.object_in_tool.rotation
        out = []
        for p in sorted(t.poses, key=lambda p: -p.probability):
            normal = rot @ (-p.support_normal)
            true_pose = make_pose(true_verts, normal, com, p.probability)
            if true_pose is None or not gripper.spared_by(true_pose.normal, true_pose.offset):
                continue
            out.append(make_pose(seen, normal, com, p.probability) or true_pose)
        return out
