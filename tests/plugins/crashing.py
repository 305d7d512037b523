"""Stable-pose plug-ins that take their trial's process down in the ways a runner must survive."""

from __future__ import annotations

import ctypes
import time

from placebench.perception.object_model import ObjectModel
from placebench.stable_pose import GripperModel, StablePose, StablePoseAlgorithm


class Segfault(StablePoseAlgorithm):
    """Dereferences a null pointer."""

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        ctypes.string_at(0)
        return []


class Hang(StablePoseAlgorithm):
    """Never returns."""

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        while True:
            time.sleep(1.0)


class Raise(StablePoseAlgorithm):
    """Raises."""

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        raise ValueError("a bug in a plug-in")


class Hog(StablePoseAlgorithm):
    """Allocates far more memory than any trial may have."""

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        hoard = bytearray(64 * 1024**3)
        del hoard
        return []
