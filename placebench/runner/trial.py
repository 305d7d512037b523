"""One trial, start to verdict: generate the scene, run the pipeline, judge, make a tidy row.

This is the unit of work the runner hands to its workers. It is the one place that holds both the
pipeline (which sees only the :class:`~placebench.robot.interface.RobotInterface`) and the
ground truth (which only the judge, and stages named ``oracle``, may read).

Random streams: the scene comes from the trial's generator, the pipeline and the judge from their
own streams of the same seed (:mod:`placebench.seeding`), so the same (master seed, suite, trial)
gives the same row on any worker, in any order.
"""

from __future__ import annotations

import logging
import math
import time
from typing import Any

from placebench.config import SceneMode
from placebench.evaluation.placing_judge import PlacingVerdict, judge_placing
from placebench.evaluation.trial_row import RowBuilder
from placebench.evaluation.trial_world import TrialWorld, build_trial_world
from placebench.geometry.pose import Pose
from placebench.outcomes import FailureReason, Stage
from placebench.pipeline.pipeline import Pipeline, PipelineResult
from placebench.runner.robot_free_trial import robot_free_trial
from placebench.runner.stage_metrics import ProgressHook, StageJudge
from placebench.runner.trial_images import save_images
from placebench.runner.trial_log import trial_log
from placebench.runner.trial_recording import TrialRecorder
from placebench.runner.trial_spec import (
    BROKEN,
    ERROR,
    FAILURE,
    LOGS,
    SUCCESS,
    TrialResult,
    TrialSpec,
    base_row,
    error_row,
)
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import SceneGenerationError, SceneTruth
from placebench.seeding import Stream, stream_seed, trial_seed

logger = logging.getLogger(__name__)


def _pose_columns(prefix: str, pose: Pose) -> dict[str, float]:
    cols = {f"{prefix}_pos_{a}": float(v) for a, v in zip("xyz", pose.position, strict=True)}
    cols.update({f"{prefix}_quat_{a}": float(v) for a, v in zip("wxyz", pose.quaternion, strict=True)})
    return cols


def run_trial(spec: TrialSpec, on_progress: ProgressHook | None = None) -> TrialResult:
    """Runs and judges one trial; never raises for anything that happens inside the trial.

    The row holds the ids, the algorithms (``algo_<stage>``), ``outcome`` (success, failure,
    error), ``failure_stage``/``failure_reason``/``message``, per-stage ``time_<stage>`` (wall s)
    and ``sim_<stage>`` (simulated s), the stage metrics (``surface_detection``, ``object_model``,
    ``stable_pose``, ``base_approach``, ``placing``; missing where the stage did not start), the
    predicted support normal in the object's frame, the intended and final object poses, and the
    judge's measurements (the columns: :mod:`placebench.evaluation.trial_row`).

    With ``spec.run_dir`` the trial writes its log (``logs/``), and its recording (``recordings/``)
    where ``spec.record`` keeps trials of its outcome.

    Args:
        spec: The trial.
        on_progress: Called as each pipeline stage starts, with the row so far (the isolating
            runner keeps it, so that a crash or a hang of the trial's process is charged to the
            stage that was running and loses nothing judged before).
    """
    with trial_log(spec.artifact(LOGS, ".log")):
        logger.info(
            "trial %d of suite %s (group %d, master seed %d, seed %d)",
            spec.trial,
            spec.suite.name,
            spec.group,
            spec.master_seed,
            trial_seed(spec.master_seed, spec.suite.name, spec.trial),
        )
        result = _run_trial(spec, on_progress)
        row = result.row
        logger.info(
            "outcome %s%s",
            row.get("outcome"),
            f" at {row['failure_stage']}: {row['failure_reason']}" if row.get("failure_stage") else "",
        )
        return result


def _run_trial(spec: TrialSpec, on_progress: ProgressHook | None) -> TrialResult:
    wall0 = time.perf_counter()
    row = base_row(spec)
    if spec.run_dir is not None:
        row["log"] = f"{LOGS}/{spec.stem}.log"
    if spec.suite.mode is SceneMode.ROBOT_FREE:
        return robot_free_trial(spec, row, wall0, on_progress)
    try:
        scene = generate_scene(spec.suite, spec.trial, spec.master_seed, spec.objects_dir)
    except SceneGenerationError as exc:
        logger.warning("no scene: %s", exc)
        row = RowBuilder(
            error_row(
                spec, Stage.PREPARE, FailureReason.SCENE_GENERATION_FAILED, str(exc), row.freeze().as_dict()
            )
        )
        row["time_total"] = time.perf_counter() - wall0
        return TrialResult(row.freeze().as_dict())
    row.update(_scene_columns(scene.truth))
    row["time_scene"] = time.perf_counter() - wall0
    logger.info("scene: %s held in the %s gripper, %d surfaces", row["object"], row["side"], row["surfaces"])
    seed = (spec.master_seed, spec.suite.name, spec.trial)
    world = build_trial_world(
        scene, spec.suite.robot.grasp_mode, stream_seed(*seed, Stream.SENSORS), depth=spec.suite.sensors.depth
    )
    row["depth_backend"] = world.robot.depth_backend.value
    pipeline = Pipeline(spec.algorithms)
    judge = StageJudge(row, world, stream_seed(*seed, Stream.JUDGE), pipeline.stable_pose, on_progress)
    recorder = TrialRecorder(spec, world, judge.started, judge.succeeded)
    result = pipeline.run(
        world.robot, world.side, stream_seed(*seed, Stream.PIPELINE), recorder.succeeded, recorder.started
    )
    times: dict[str, float] = {}
    for record in result.records:  # a stage run again after a hand-over counts both runs
        for kind, value in (("time", record.wall_time), ("sim", record.sim_time)):
            key = f"{kind}_{record.stage.value}"
            times[key] = times.get(key, 0.0) + value
    row.update(times)
    if result.failed is not None:
        judge.failed(result.failed)
    verdict = _verdict(row, spec, world, result, judge.object_in_tool, judge.surface_body)
    row["object_struck"] = ",".join(world.monitor.object_struck(judge.surface_body))
    row["sim_total"] = world.sim.time
    if verdict is not None:
        logger.info("verdict: %s", row.get("message") or "placed")
    row.update(recorder.finish(result, row.freeze().as_dict()))
    if spec.images.keeps(row.get("outcome")):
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
        "clutter_placed": len(truth.clutter),
        "clutter_coverage": round(truth.clutter_coverage, 4),
        "surfaces": len(truth.surfaces),
    }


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
                    "outcome": ERROR if failed.failure in BROKEN else FAILURE,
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
            "crowded_site": place.site.crowded if place.site is not None else None,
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
