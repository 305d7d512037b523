"""Stable-pose plug-ins that misbehave in the ways the fault tests feed the runner."""

from __future__ import annotations

import os
import sys

from placebench.perception.object_model import ObjectModel
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm


class ReturnsString(StablePoseAlgorithm):
    """Returns a string where a list of stable poses belongs (garbage output)."""

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        return "the flat side"  # type: ignore[return-value]


class ReturnsNothing(StablePoseAlgorithm):
    """Returns no stable pose at all."""

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        return []


class Exits(StablePoseAlgorithm):
    """Calls ``sys.exit(3)`` inside the stage."""

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        sys.exit(3)


class HardExit(StablePoseAlgorithm):
    """Ends its process with ``os._exit(7)``: no exception, no row."""

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        os._exit(7)


class NotAPlugin:
    """A class that is not a stable-pose algorithm."""
