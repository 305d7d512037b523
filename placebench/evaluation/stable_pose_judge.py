"""The robot-free check of a stable pose (benchmark version 2): release it as a robot does.

The object is released with the predicted face down, its lowest point touching a horizontal
plane, under :data:`~placebench.scene.ground_truth.PERTURBATIONS` seeded disturbances of the
kind a real release gives and the ground truth's survival test uses (a 3 deg tilt about a
horizontal axis and a 1.5 rad/s kick about it, the axes 45 deg apart from a random offset, a
random yaw each). The prediction is right when every draw settles (the benchmark's settle rule,
within 3 s) turning less than 10 deg from the untilted set-down pose: a can laid on its side
rolls away under the kick, as it does after a real release. The world is physics-only, with
the trial scene's own options (``scene.physics_world``).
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
    perturbation_axes,
    perturbed_release,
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
        success: Every draw settled in time with drift below 10 deg.
        settled: Whether every draw settled within the timeout.
        drift: The largest rotation between the set-down and a final pose, radians.
    """

    success: bool
    settled: bool
    drift: float


def judge_resting(obj: PhysicalObject, outward_normal: ArrayLike, rng: np.random.Generator) -> RestingVerdict:
    """Releases ``obj`` on a plane with ``outward_normal`` (object frame) down, disturbed; judges it.

    Args:
        obj: The physical object (its true mesh and mass).
        outward_normal: The predicted face's outward normal in the object's own frame, shape (3,).
        rng: The judge's generator (the yaws and the disturbance axes).
    """
    model = resting_world(obj)
    data = mujoco.MjData(model)
    normal = np.asarray(outward_normal, dtype=float)
    settled, drift = True, 0.0
    for axis in perturbation_axes(rng):
        quat = quaternion_for_normal(normal, float(rng.uniform(-math.pi, math.pi)))
        settled &= perturbed_release(model, data, obj, quat, axis, timeout=SETTLE.timeout)
        drift = max(drift, quat_angle(quat, data.qpos[3:7]))
    return RestingVerdict(bool(settled and drift < MAX_DRIFT), bool(settled), float(drift))


def face_in_truth(outward_normal: ArrayLike, truth: tuple[StablePoseTruth, ...]) -> bool:
    """Whether a predicted face (outward normal, object frame) is one of the true stable faces."""
    n = np.asarray(outward_normal, dtype=float)
    n = n / np.linalg.norm(n)
    return any(float(n @ p.support_normal) > math.cos(FACE_MATCH) for p in truth)


def judge_resting_v1(
    obj: PhysicalObject, outward_normal: ArrayLike, rng: np.random.Generator
) -> RestingVerdict:
    """Benchmark version 1's check, kept only to measure how the versions differ.

    The object set down exactly on the predicted face, undisturbed, in version 1's world (only
    the timestep, integrator and friction cone of ``scene.xml``). Recorded as
    ``stable_pose_v1``; never a verdict of version 2.
    """
    model = resting_world(obj, v1_world=True)
    data = mujoco.MjData(model)
    yaw = float(rng.uniform(-math.pi, math.pi))
    quat = quaternion_for_normal(np.asarray(outward_normal, dtype=float), yaw)
    place_on_plane(model, data, obj, quat, gap=0.0)
    settled = settle_on_plane(model, data, timeout=SETTLE.timeout)
    drift = quat_angle(quat, data.qpos[3:7])
    return RestingVerdict(bool(settled and drift < MAX_DRIFT), bool(settled), float(drift))
