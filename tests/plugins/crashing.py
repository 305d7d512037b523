"""Stable-pose plug-ins that take their trial's process down in the ways a runner must survive."""

from __future__ import annotations

import ctypes
import time

from placebench.perception.object_model import ObjectModel
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm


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


class KillRayWorkerOnce(StablePoseAlgorithm):
    """On its first attempt, kills the Ray worker running the trial (then works as ``thesis``).

    The trial runs in a child of the fork server, a child of the Ray worker: the worker is its
    grandparent. The marker file (``PLACEBENCH_KILL_MARKER``) records the attempts.
    """

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        import os
        import signal
        from pathlib import Path

        from placebench.stable_pose.thesis import ThesisStablePose

        marker = Path(os.environ["PLACEBENCH_KILL_MARKER"])
        attempts = int(marker.read_text()) if marker.exists() else 0
        marker.write_text(str(attempts + 1))
        if attempts == 0:
            server = os.getppid()
            worker = int(Path(f"/proc/{server}/stat").read_text().split(")")[-1].split()[1])
            os.kill(worker, signal.SIGKILL)
            time.sleep(30)  # the worker is gone; this process waits to be abandoned
        return ThesisStablePose().compute(model, gripper)
