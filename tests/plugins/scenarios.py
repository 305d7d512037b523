"""Plug-ins that construct failure scenarios for the pipeline tests (one failure each)."""

from __future__ import annotations

import math

import numpy as np

from placebench.motion.approach import Approacher, ApproachResult
from placebench.perception.context import StageContext
from placebench.perception.multiview import MultiviewModeller, ScanResult
from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface
from placebench.robot.interface import RobotInterface
from placebench.robot.names import Side
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm, support_frame
from placebench.stable_pose.thesis import ThesisStablePose


class StayPut(Approacher):
    """Never drives: a table across the room stays out of the arm's reach."""

    name = "stay-put"

    def run(
        self, robot: RobotInterface, surface: Surface, context: StageContext, rng: np.random.Generator
    ) -> ApproachResult:
        return ApproachResult(robot.base.pose(), True, 0.0, 0.0, True)


class ClumsyModeller(MultiviewModeller):
    """Scans, then lets go of the object."""

    name = "clumsy"

    def run(self, robot: RobotInterface, side: Side, rng: np.random.Generator) -> ScanResult:
        result = super().run(robot, side, rng)
        robot.gripper(side).open()
        robot.wait(0.5)
        return result


class ToppledPose(StablePoseAlgorithm):
    """The thesis's best face tilted by 35 deg: the object is set down on an edge and topples."""

    name = "toppled"

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        best = ThesisStablePose().compute(model, gripper)[0]
        axis = best.support_in_tool.rotation[:, 0]  # in the support plane
        tilt = math.radians(35.0)
        n = math.cos(tilt) * best.normal + math.sin(tilt) * np.cross(axis, best.normal)
        offset = -float((model.points @ n).min())  # the plane touches the lowest point (an edge)
        frame = support_frame(n, offset, best.com)
        return [StablePose(n, offset, best.polygon, best.com, 1.0, frame)]


class BrokenPose(StablePoseAlgorithm):
    """A plug-in with a bug."""

    name = "broken"

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        raise RuntimeError("this plug-in has a bug")
