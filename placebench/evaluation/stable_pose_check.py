"""One robot-free check of a stable-pose plug-in's prediction, shared by every robot-free judge.

The ``stable-pose`` suite's trials and ``placebench stable-pose`` both predict on a model with
known truth and judge the best-ranked face with :func:`~.stable_pose_judge.judge_resting`;
this module is the one place that does it, so both name failures alike and treat a plug-in
that raises alike (``error``, recorded, never raised).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from placebench.evaluation.stable_pose_judge import face_in_truth, judge_resting, judge_resting_v1
from placebench.geometry.pose import Pose
from placebench.outcomes import FailureReason
from placebench.perception.object_model import ObjectModel
from placebench.pipeline.output_checks import InvalidOutputError, check_stable_poses
from placebench.scene.ground_truth import StablePoseTruth
from placebench.scene.physical_object import PhysicalObject
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.oracle import OracleStablePose, OracleTruth
from placebench.stable_pose.stable_pose import StablePoseAlgorithm


@dataclass(frozen=True)
class ModelInput:
    """A model with its ground truth.

    Attributes:
        model: The model (tool frame).
        gripper: The gripper boxes at the grasp's finger gap.
        object_in_tool: The object's true pose in the tool frame.
    """

    model: ObjectModel
    gripper: GripperModel
    object_in_tool: Pose


@dataclass(frozen=True)
class PredictionCheck:
    """The verdict on one prediction.

    Attributes:
        success: The best-ranked face settled with drift below the limit.
        failure: Why not (None on success): ``no_stable_pose``, ``wrong_pose`` (settled, turned too
            far), ``unstable_after_release`` (did not settle), ``invalid_output`` (not a valid list
            of stable poses: NaN, a non-unit normal, a degenerate polygon) or ``error`` (the plug-in
            raised).
        message: What happened (the exception for ``error``).
        time_s: Wall seconds the prediction took.
        outward: The predicted face's outward normal in the object's own frame, shape (3,)
            (None without a prediction).
        settled: Whether the object settled (False without a prediction).
        drift: Rotation between set-down and settled pose, radians (nan without a prediction).
        face_in_truth: Whether the predicted face is one of the true stable faces.
        success_v1: Benchmark version 1's verdict on the same face (undisturbed set-down), for
            measuring how the versions differ (None without a prediction).
    """

    success: bool
    failure: FailureReason | None
    message: str
    time_s: float
    outward: NDArray[np.float64] | None = None
    settled: bool = False
    drift: float = float("nan")
    face_in_truth: bool = False
    success_v1: bool | None = None


def check_prediction(
    algorithm: StablePoseAlgorithm,
    given: ModelInput,
    obj: PhysicalObject,
    truth: tuple[StablePoseTruth, ...],
    rng: np.random.Generator,
) -> PredictionCheck:
    """Predicts with ``algorithm`` on ``given`` and judges the best-ranked face on a plane.

    Args:
        algorithm: The stable-pose plug-in (an oracle is bound to the truth first).
        given: The model and its truth.
        obj: The physical object.
        truth: Its ground-truth stable poses.
        rng: The judge's generator (the set-down yaw).
    """
    if isinstance(algorithm, OracleStablePose):
        algorithm.bind(OracleTruth(obj.mesh, given.object_in_tool, obj.com, truth))
    t = time.perf_counter()
    try:
        poses = algorithm.compute(given.model, given.gripper)
    except Exception as exc:  # a plug-in's bug is a recorded failure, never a crash
        return PredictionCheck(
            False, FailureReason.ERROR, f"{type(exc).__name__}: {exc}", time.perf_counter() - t
        )
    elapsed = time.perf_counter() - t
    try:
        check_stable_poses(poses)
    except InvalidOutputError as exc:
        return PredictionCheck(False, FailureReason.INVALID_OUTPUT, exc.message, elapsed)
    if not poses:
        return PredictionCheck(False, FailureReason.NO_STABLE_POSE, "no stable pose", elapsed)
    outward = given.object_in_tool.rotation.T @ (-poses[0].normal)
    verdict = judge_resting(obj, outward, rng)
    v1 = judge_resting_v1(obj, outward, rng)  # after the version 2 draws: they stay as they were
    failure = None
    if not verdict.success:
        failure = FailureReason.WRONG_POSE if verdict.settled else FailureReason.UNSTABLE_AFTER_RELEASE
    return PredictionCheck(
        verdict.success,
        failure,
        "",
        elapsed,
        outward,
        verdict.settled,
        verdict.drift,
        face_in_truth(outward, truth),
        v1.success,
    )
