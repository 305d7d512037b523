"""A trial of a robot-free suite (``stable-pose``): predict on a perfect model, set down, judge."""

from __future__ import annotations

import math
import time

from placebench.evaluation.stable_pose_benchmark import perfect_input
from placebench.evaluation.stable_pose_check import check_prediction
from placebench.evaluation.trial_row import RowBuilder
from placebench.outcomes import FailureReason, Stage
from placebench.pipeline.catalog import STABLE_POSE
from placebench.runner.stage_metrics import ProgressHook
from placebench.runner.trial_spec import FAILURE, SUCCESS, TrialResult, TrialSpec, error_row
from placebench.scene.grasp_sampler import GraspSamplingError
from placebench.scene.ground_truth import stable_poses
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import SceneGenerationError
from placebench.seeding import Stream, stream_rng


def robot_free_trial(
    spec: TrialSpec, row: RowBuilder, wall0: float, on_progress: ProgressHook | None = None
) -> TrialResult:
    """A trial of a robot-free suite (``stable-pose``): predict on a perfect model, release, judge.

    Args:
        spec: The trial.
        row: Its row so far (identity columns).
        wall0: Wall time the trial started (``time.perf_counter``).
        on_progress: Told when the prediction starts, so that a crash or hang of the plug-in is
            charged to ``stable_pose`` by the isolating runner.
    """
    try:
        scene = generate_scene(spec.suite, spec.trial, spec.master_seed, spec.objects_dir)
    except SceneGenerationError as exc:
        return TrialResult(error_row(spec, Stage.PREPARE, FailureReason.SCENE_GENERATION_FAILED, str(exc)))
    truth, obj = scene.truth, scene.held
    assert obj is not None
    row.update(
        {"object": truth.held_object, "object_class": truth.object_class.value if truth.object_class else ""}
    )
    rng = stream_rng(spec.master_seed, spec.suite.name, spec.trial, Stream.PIPELINE)
    try:
        model_input = perfect_input(obj, rng)
    except GraspSamplingError as exc:
        return TrialResult(
            {
                **row.freeze(),
                **error_row(spec, Stage.PREPARE, FailureReason.SCENE_GENERATION_FAILED, str(exc)),
            }
        )
    algorithm = STABLE_POSE.create(spec.algorithms.stable_pose)
    judge_rng = stream_rng(spec.master_seed, spec.suite.name, spec.trial, Stream.JUDGE)
    if on_progress is not None:
        on_progress(Stage.STABLE_POSE, row.freeze().as_dict())
    check = check_prediction(algorithm, model_input, obj, stable_poses(obj), judge_rng)
    if check.failure is FailureReason.ERROR:
        return TrialResult(
            {**row.freeze(), **error_row(spec, Stage.STABLE_POSE, FailureReason.ERROR, check.message)}
        )
    row["time_stable_pose"] = check.time_s
    if check.outward is not None:
        row.update({f"support_normal_{a}": float(v) for a, v in zip("xyz", check.outward, strict=True)})
        row["stable_pose_drift_deg"] = math.degrees(check.drift)
        row["stable_pose_v1"] = check.success_v1
    row.update(
        {
            "stable_pose": check.success,
            "outcome": SUCCESS if check.success else FAILURE,
            "failure_stage": "" if check.success else Stage.STABLE_POSE.value,
            "failure_reason": check.failure.value if check.failure else "",
            "message": check.message,
        }
    )
    row["time_total"] = time.perf_counter() - wall0
    return TrialResult(row.freeze().as_dict(), scene)
