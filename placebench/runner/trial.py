"""One trial, start to verdict: generate the scene, run the pipeline, judge, make a tidy row.

This is the unit of work the runner hands to its workers. It is the one place that holds both the
pipeline (which sees only the :class:`~placebench.robot.interface.RobotInterface`) and the
ground truth (which only the judge, and stages named ``oracle``, may read).

Random streams: the scene comes from the trial's generator, the pipeline and the judge from their
own streams of the same seed (:mod:`placebench.seeding`), so the same (master seed, suite, trial)
gives the same row on any worker, in any order.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from placebench.config import SceneMode
from placebench.evaluation.placing_judge import PlacingVerdict, judge_placing
from placebench.evaluation.stable_pose_judge import judge_resting
from placebench.evaluation.surface_metrics import judge_surface
from placebench.evaluation.trial_row import RowBuilder
from placebench.evaluation.trial_world import TrialWorld, build_trial_world
from placebench.geometry.pose import Pose
from placebench.outcomes import FailureReason, Stage
from placebench.pipeline.pipeline import Pipeline, PipelineResult
from placebench.runner.robot_free_trial import robot_free_trial
from placebench.runner.trial_images import save_images
from placebench.runner.trial_spec import (
    ERROR,
    FAILURE,
    SUCCESS,
    ImagePolicy,
    TrialResult,
    TrialSpec,
    base_row,
    error_row,
)
from placebench.scene.ground_truth import stable_poses
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import SceneGenerationError, SceneTruth, TrialScene
from placebench.seeding import Stream, stream_rng
from placebench.stable_pose.oracle import OracleStablePose, OracleTruth


def _pose_columns(prefix: str, pose: Pose) -> dict[str, float]:
    cols = {f"{prefix}_pos_{a}": float(v) for a, v in zip("xyz", pose.position, strict=True)}
    cols.update({f"{prefix}_quat_{a}": float(v) for a, v in zip("wxyz", pose.quaternion, strict=True)})
    return cols


def run_trial(spec: TrialSpec) -> TrialResult:
    """Runs and judges one trial; never raises for anything that happens inside the trial.

    The row holds the ids, the algorithms (``algo_<stage>``), ``outcome`` (success, failure,
    error), ``failure_stage``/``failure_reason``/``message``, per-stage ``time_<stage>`` (wall s)
    and ``sim_<stage>`` (simulated s), the stage metrics (``surface_detection``, ``object_model``,
    ``stable_pose``, ``base_approach``, ``placing``; missing where the stage did not run), the
    predicted support normal in the object's frame, the intended and final object poses, and the
    judge's measurements (the columns: :mod:`placebench.evaluation.trial_row`).
    """
    wall0 = time.perf_counter()
    row = base_row(spec)
    if spec.suite.mode is SceneMode.ROBOT_FREE:
        return robot_free_trial(spec, row, wall0)
    try:
        scene = generate_scene(spec.suite, spec.trial, spec.master_seed, spec.objects_dir)
    except SceneGenerationError as exc:
        row = RowBuilder(error_row(spec, Stage.PREPARE, FailureReason.SCENE_GENERATION_FAILED, str(exc)))
        row["time_total"] = time.perf_counter() - wall0
        return TrialResult(row.freeze().as_dict())
    row.update(_scene_columns(scene.truth))
    row["time_scene"] = time.perf_counter() - wall0
    world = build_trial_world(scene, spec.suite.robot.grasp_mode)
    pipeline = Pipeline(spec.algorithms)
    seed = (spec.master_seed, spec.suite.name, spec.trial)
    snapshots: dict[Stage, Pose] = {}

    def observe(stage: Stage) -> None:  # the judge's snapshots of the truth between stages
        snapshots[stage] = world.object_in_tool()
        if stage is Stage.MODEL_OBJECT and isinstance(pipeline.stable_pose, OracleStablePose):
            assert scene.held is not None
            pipeline.stable_pose.bind(
                OracleTruth(scene.held.mesh, snapshots[stage], scene.held.com, stable_poses(scene.held))
            )

    result = pipeline.run(world.robot, world.side, stream_rng(*seed, Stream.PIPELINE), observe)
    for record in result.records:
        row[f"time_{record.stage.value}"] = record.wall_time
        row[f"sim_{record.stage.value}"] = record.sim_time
    object_in_tool = snapshots.get(Stage.MODEL_OBJECT)
    surface_body = _stage_metrics(row, result, scene, object_in_tool, stream_rng(*seed, Stream.JUDGE))
    verdict = _verdict(row, spec, world, result, object_in_tool, surface_body)
    row["sim_total"] = world.sim.time
    if spec.images is ImagePolicy.ALL or (
        spec.images is ImagePolicy.FAILURES and row.get("outcome") != SUCCESS
    ):
        row.update(save_images(spec, scene, world.sim))
    row["time_total"] = time.perf_counter() - wall0
    return TrialResult(row.freeze().as_dict(), scene, result, verdict)


def _scene_columns(truth: SceneTruth) -> dict[str, Any]:
    """The scene's facts recorded with the trial (truth, for analysis)."""
    assert truth.side is not None
    return {
        "object": truth.held_object,
        "object_class": truth.object_class.value if truth.object_class else "",
        "side": truth.side.value,
        "clutter_level": truth.clutter_level,
        "clutter_coverage": round(truth.clutter_coverage, 4),
        "surfaces": len(truth.surfaces),
    }


def _stage_metrics(
    row: RowBuilder,
    result: PipelineResult,
    scene: TrialScene,
    object_in_tool: Pose | None,
    judge_rng: np.random.Generator,
) -> str | None:
    """Writes each stage's metric; returns the true surface the found one matched (None if none)."""
    assert scene.held is not None
    stages = {r.stage: r for r in result.records}
    if Stage.MODEL_OBJECT in stages:
        row["object_model"] = result.scan is not None
    if result.scan is not None:
        row["model_points"] = len(result.scan.model.points)
    if result.pose is not None and object_in_tool is not None:
        outward = object_in_tool.rotation.T @ (-result.pose.normal)
        row.update({f"support_normal_{a}": float(v) for a, v in zip("xyz", outward, strict=True)})
        resting = judge_resting(scene.held, outward, judge_rng)
        row["stable_pose"] = resting.success
        row["stable_pose_drift_deg"] = math.degrees(resting.drift)
    elif Stage.STABLE_POSE in stages:
        row["stable_pose"] = False
    surface_body: str | None = None
    if Stage.FIND_SURFACE in stages:
        surface_verdict = judge_surface(result.surface, scene.truth)
        row["surface_detection"] = surface_verdict.success
        surface_body = surface_verdict.matched
    if Stage.APPROACH in stages:
        row["base_approach"] = result.approach is not None and result.approach.reached
    return surface_body


def _verdict(
    row: RowBuilder,
    spec: TrialSpec,
    world: TrialWorld,
    result: PipelineResult,
    object_in_tool: Pose | None,
    surface_body: str | None,
) -> PlacingVerdict | None:
    """Judges a released object (or records where the pipeline stopped); writes the outcome."""
    failed = result.failed
    place = result.place
    if place is None or not place.released or place.tool_pose is None or place.release_time is None:
        if failed is not None and failed.failure is not None:
            row.update(
                {
                    "placing": False,
                    "outcome": ERROR if failed.failure is FailureReason.ERROR else FAILURE,
                    "failure_stage": failed.stage.value,
                    "failure_reason": failed.failure.value,
                    "message": failed.message[:1000],
                }
            )
            if place is not None:
                row["candidates"] = place.candidates
        return None
    assert object_in_tool is not None
    intended = place.tool_pose @ object_in_tool
    world.monitor.watch_collisions = False  # the motions are over; the object settles
    try:
        verdict = judge_placing(
            world.sim, world.scene.truth, world.monitor, place.release_time, intended, surface_body
        )
    except Exception as exc:  # a diverging simulation while settling is the trial's error
        row.update(error_row(spec, Stage.JUDGE, FailureReason.ERROR, f"{type(exc).__name__}: {exc}"))
        return None
    row.update(_pose_columns("intended", intended))
    row.update(_pose_columns("final", verdict.final))
    row.update(
        {
            "placing": verdict.success,
            "outcome": SUCCESS if verdict.success else FAILURE,
            "failure_stage": "" if verdict.success else Stage.PLACE.value,
            "failure_reason": verdict.failure.value if verdict.failure else "",
            "message": "" if verdict.success else _verdict_message(verdict),
            "rotation_deg": math.degrees(verdict.rotation),
            "clutter_moved": verdict.clutter_moved,
            "collisions": ",".join(sorted(verdict.collisions)),
            "resting_on": ",".join(verdict.resting_on),
            "descent_blocked": place.descent_blocked,
            "pose_rank": place.pose_rank,
            "candidates": place.candidates,
        }
    )
    return verdict


def _verdict_message(verdict: PlacingVerdict) -> str:
    return (
        f"rests on {','.join(verdict.resting_on) or 'nothing'}, "
        f"turned {math.degrees(verdict.rotation):.1f} deg, "
        f"settled={verdict.settled}, clutter moved {verdict.clutter_moved * 100:.1f} cm"
        + (f", robot touched {','.join(sorted(verdict.collisions))}" if verdict.collisions else "")
    )
