"""The robot-free check of a stable pose: set the object on a plane in that pose and simulate.

Success (benchmark version 1): the object, put down with its lowest point touching a horizontal
plane and the predicted face down, settles within 3 s with a rotation drift below 10 deg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from placebench.constants import PLACING, SETTLE
from placebench.geometry.pose import quat_angle
from placebench.scene.ground_truth import (
    StablePoseTruth,
    place_on_plane,
    quaternion_for_normal,
    resting_world,
    settle_on_plane,
)
from placebench.scene.physical_object import PhysicalObject

#: Largest rotation between the set-down and the settled pose for a stable pose, radians.
MAX_DRIFT = PLACING.stable_pose_drift
#: A predicted face matches a ground-truth stable face within this angle, radians.
FACE_MATCH = PLACING.face_match


@dataclass(frozen=True)
class RestingVerdict:
    """Outcome of the robot-free check.

    Attributes:
        success: Settled in time with drift below 10 deg.
        settled: Whether it settled within the timeout.
        drift: Rotation between the set-down and the final pose, radians.
    """

    success: bool
    settled: bool
    drift: float


def judge_resting(obj: PhysicalObject, outward_normal: ArrayLike, rng: np.random.Generator) -> RestingVerdict:
    """Sets ``obj`` on a plane with ``outward_normal`` (object frame) pointing down and simulates."""
    model = resting_world(obj)
    data = mujoco.MjData(model)
    yaw = float(rng.uniform(-math.pi, math.pi))
    quat = quaternion_for_normal(np.asarray(outward_normal, dtype=float), yaw)
    place_on_plane(model, data, obj, quat, gap=0.0)
    settled = settle_on_plane(model, data, timeout=SETTLE.timeout)
    drift = quat_angle(quat, data.qpos[3:7])
    return RestingVerdict(bool(settled and drift < MAX_DRIFT), bool(settled), float(drift))


def face_in_truth(outward_normal: ArrayLike, truth: tuple[StablePoseTruth, ...]) -> bool:
    """Whether a predicted face (outward normal, object frame) is one of the true stable faces."""
    n = np.asarray(outward_normal, dtype=float)
    n = n / np.linalg.norm(n)
    return any(float(n @ p.support_normal) > math.cos(FACE_MATCH) for p in truth)
