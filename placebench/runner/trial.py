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
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import mujoco

from placebench.choices import parse_choice
from placebench.config import SceneMode, SuiteConfig
from placebench.constants import BENCHMARK_VERSION
from placebench.evaluation.placing_judge import PlacingVerdict, judge_placing
from placebench.evaluation.stable_pose_judge import judge_resting
from placebench.evaluation.surface_metrics import judge_surface
from placebench.evaluation.trial_monitor import TrialMonitor
from placebench.geometry.pose import Pose
from placebench.outcomes import FailureReason, Stage
from placebench.pipeline.algorithms import Algorithms
from placebench.pipeline.pipeline import Pipeline, PipelineResult
from placebench.robot.driver import RobotDriver
from placebench.robot.interface import RobotInterface
from placebench.scene.ground_truth import stable_poses
from placebench.scene.scene_builder import (
    HELD_BODY,
    START_KEYFRAME,
    SceneGenerationError,
    TrialScene,
    generate_scene,
)
from placebench.seeding import Stream, stream_rng, trial_seed
from placebench.sim.simulation import Simulation
from placebench.stable_pose.oracle import OracleStablePose, OracleTruth

logger = logging.getLogger(__name__)

#: Outcome values of a trial row.
SUCCESS, FAILURE, ERROR = "success", "failure", "error"


class ImagePolicy(Enum):
    """Which trials get a start and an end PNG (``--images``)."""

    NONE = "none"
    FAILURES = "failures"
    ALL = "all"

    @staticmethod
    def parse(value: str | ImagePolicy) -> ImagePolicy:
        """Parses a user-given name (listing the valid ones if unknown)."""
        return parse_choice(ImagePolicy, value, "--images value")


@dataclass(frozen=True)
class TrialSpec:
    """What a worker needs to run one trial (picklable).

    Attributes:
        suite: The resolved suite.
        trial: Trial index.
        master_seed: The run's master seed.
        algorithms: The plug-ins.
        objects_dir: A user mesh directory replacing the suite's held objects.
        group: Index of the algorithm combination in the run.
        images: Which trials get start/end PNGs.
        image_dir: Where they go.
    """

    suite: SuiteConfig
    trial: int
    master_seed: int
    algorithms: Algorithms = field(default_factory=Algorithms)
    objects_dir: str | None = None
    group: int = 0
    images: ImagePolicy = ImagePolicy.NONE
    image_dir: str | None = None


@dataclass(frozen=True)
class TrialResult:
    """A judged trial.

    Attributes:
        row: The tidy row (see :func:`run_trial`).
        scene: The scene (None if it could not be generated).
        pipeline: What the pipeline produced (None if it did not run).
        verdict: The placing verdict (None if nothing was released).
    """

    row: dict[str, Any]
    scene: TrialScene | None = None
    pipeline: PipelineResult | None = None
    verdict: PlacingVerdict | None = None


def base_row(spec: TrialSpec) -> dict[str, Any]:
    """The identifying columns every row starts with."""
    row: dict[str, Any] = {
        "suite": spec.suite.name,
        "group": spec.group,
        "trial": spec.trial,
        "master_seed": spec.master_seed,
        "seed": trial_seed(spec.master_seed, spec.suite.name, spec.trial),
        "benchmark_version": BENCHMARK_VERSION,
    }
    row.update({f"algo_{k}": v for k, v in spec.algorithms.recorded().items()})
    return row


def error_row(spec: TrialSpec, stage: Stage, reason: FailureReason, message: str) -> dict[str, Any]:
    """The row of a trial that could not run to its verdict (crash, timeout, no scene).

    A crash or a timeout counts as a placing failure; a scene that could not be generated is no
    trial of the pipeline at all (no ``placing`` value).
    """
    row = {
        **base_row(spec),
        "outcome": ERROR if reason in (FailureReason.ERROR, FailureReason.TIMEOUT) else FAILURE,
        "failure_stage": stage.value,
        "failure_reason": reason.value,
        "message": message[:1000],
    }
    if reason is not FailureReason.SCENE_GENERATION_FAILED:
        row["placing"] = False
    return row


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
    judge's measurements.
    """
    wall0 = time.perf_counter()
    row = base_row(spec)
    if spec.suite.mode is SceneMode.ROBOT_FREE:
        return _robot_free_trial(spec, row, wall0)
    try:
        scene = generate_scene(spec.suite, spec.trial, spec.master_seed, spec.objects_dir)
    except SceneGenerationError as exc:
        row = error_row(spec, Stage.PREPARE, FailureReason.SCENE_GENERATION_FAILED, str(exc))
        row["time_total"] = time.perf_counter() - wall0
        return TrialResult(row)
    truth = scene.truth
    assert truth.side is not None
    assert scene.held is not None
    row.update(
        {
            "object": truth.held_object,
            "object_class": truth.object_class.value if truth.object_class else "",
            "side": truth.side.value,
            "clutter_level": truth.clutter_level,
            "clutter_coverage": round(truth.clutter_coverage, 4),
            "surfaces": len(truth.surfaces),
            "time_scene": time.perf_counter() - wall0,
        }
    )
    sim = Simulation(scene.model)
    sim.reset(START_KEYFRAME)
    driver = RobotDriver(sim, grasp_mode=spec.suite.robot.grasp_mode)
    monitor = TrialMonitor(scene.model, HELD_BODY)
    sim.add_controller(monitor)
    robot = RobotInterface(sim, driver)
    pipeline = Pipeline(spec.algorithms)
    seed = (spec.master_seed, spec.suite.name, spec.trial)
    tool_pose = driver.arm(truth.side).tool_pose
    held = scene.model.body(HELD_BODY).id
    snapshots: dict[Stage, Pose] = {}

    def observe(stage: Stage) -> None:  # the judge's snapshots of the truth between stages
        obj = Pose.from_arrays(sim.data.xpos[held].copy(), sim.data.xquat[held].copy())
        snapshots[stage] = tool_pose().inverse() @ obj
        if stage is Stage.MODEL_OBJECT and isinstance(pipeline.stable_pose, OracleStablePose):
            assert scene.held is not None
            pipeline.stable_pose.bind(
                OracleTruth(scene.held.mesh, snapshots[stage], scene.held.com, stable_poses(scene.held))
            )

    result = pipeline.run(robot, truth.side, stream_rng(*seed, Stream.PIPELINE), observe)
    for record in result.records:
        row[f"time_{record.stage.value}"] = record.wall_time
        row[f"sim_{record.stage.value}"] = record.sim_time
    judge_rng = stream_rng(*seed, Stream.JUDGE)
    verdict: PlacingVerdict | None = None

    # Stage metrics.
    stages = {r.stage: r for r in result.records}
    if Stage.MODEL_OBJECT in stages:
        row["object_model"] = result.scan is not None
    if result.scan is not None:
        row["model_points"] = len(result.scan.model.points)
    object_in_tool = snapshots.get(Stage.MODEL_OBJECT)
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
        surface_verdict = judge_surface(result.surface, truth)
        row["surface_detection"] = surface_verdict.success
        surface_body = surface_verdict.matched
    if Stage.APPROACH in stages:
        row["base_approach"] = result.approach is not None and result.approach.reached

    # The verdict.
    failed = result.failed
    place = result.place
    if (
        place is not None
        and place.released
        and place.tool_pose is not None
        and place.release_time is not None
    ):
        assert object_in_tool is not None
        intended = place.tool_pose @ object_in_tool
        monitor.watch_collisions = False  # the motions are over; the object settles
        try:
            verdict = judge_placing(sim, truth, monitor, place.release_time, intended, surface_body)
        except Exception as exc:  # a diverging simulation while settling is the trial's error
            row.update(error_row(spec, Stage.JUDGE, FailureReason.ERROR, f"{type(exc).__name__}: {exc}"))
        else:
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
    elif failed is not None and failed.failure is not None:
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
    row["sim_total"] = sim.time
    if spec.images is ImagePolicy.ALL or (
        spec.images is ImagePolicy.FAILURES and row.get("outcome") != SUCCESS
    ):
        row.update(_save_images(spec, scene, sim))
    row["time_total"] = time.perf_counter() - wall0
    return TrialResult(row, scene, result, verdict)


def _save_images(spec: TrialSpec, scene: TrialScene, sim: Simulation) -> dict[str, str]:
    """Start and end overview PNGs of a trial (needs an OpenGL context, e.g. ``MUJOCO_GL=egl``)."""
    from placebench.scene.render import render_overview, save_png

    out = Path(spec.image_dir or "images")
    stem = f"g{spec.group:03d}-t{spec.trial:06d}"
    paths = {"image_start": str(out / f"{stem}-start.png"), "image_end": str(out / f"{stem}-end.png")}
    try:
        start = mujoco.MjData(scene.model)
        mujoco.mj_resetDataKeyframe(scene.model, start, scene.model.key(START_KEYFRAME).id)
        mujoco.mj_forward(scene.model, start)
        out.mkdir(parents=True, exist_ok=True)
        save_png(render_overview(scene.model, start), paths["image_start"])
        save_png(render_overview(scene.model, sim.data), paths["image_end"])
    except Exception as exc:  # no GL context: the trial's result stands without its pictures
        logger.warning("trial %d: no images (%s)", spec.trial, exc)
        return {"image_error": str(exc)[:200]}
    return paths


def _robot_free_trial(spec: TrialSpec, row: dict[str, Any], wall0: float) -> TrialResult:
    """A trial of a robot-free suite (``stable-pose``): predict on a perfect model, set down, judge."""
    from placebench.evaluation.stable_pose_benchmark import perfect_input
    from placebench.pipeline.catalog import STABLE_POSE
    from placebench.scene.grasp_sampler import GraspSamplingError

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
            {**row, **error_row(spec, Stage.PREPARE, FailureReason.SCENE_GENERATION_FAILED, str(exc))}
        )
    algorithm = STABLE_POSE.create(spec.algorithms.stable_pose)
    if isinstance(algorithm, OracleStablePose):
        algorithm.bind(OracleTruth(obj.mesh, model_input.object_in_tool, obj.com, stable_poses(obj)))
    t = time.perf_counter()
    try:
        poses = algorithm.compute(model_input.model, model_input.gripper)
    except Exception as exc:
        return TrialResult(
            {**row, **error_row(spec, Stage.STABLE_POSE, FailureReason.ERROR, f"{type(exc).__name__}: {exc}")}
        )
    row["time_stable_pose"] = time.perf_counter() - t
    if not poses:
        row.update(
            {
                "stable_pose": False,
                "outcome": FAILURE,
                "failure_stage": Stage.STABLE_POSE.value,
                "failure_reason": FailureReason.NO_STABLE_POSE.value,
                "message": "no stable pose",
            }
        )
    else:
        outward = model_input.object_in_tool.rotation.T @ (-poses[0].normal)
        row.update({f"support_normal_{a}": float(v) for a, v in zip("xyz", outward, strict=True)})
        verdict = judge_resting(
            obj, outward, stream_rng(spec.master_seed, spec.suite.name, spec.trial, Stream.JUDGE)
        )
        ok = verdict.success
        row.update(
            {
                "stable_pose": ok,
                "stable_pose_drift_deg": math.degrees(verdict.drift),
                "outcome": SUCCESS if ok else FAILURE,
                "failure_stage": "" if ok else Stage.STABLE_POSE.value,
                "failure_reason": ""
                if ok
                else (
                    FailureReason.WRONG_POSE.value
                    if verdict.settled
                    else FailureReason.UNSTABLE_AFTER_RELEASE.value
                ),
                "message": "",
            }
        )
    row["time_total"] = time.perf_counter() - wall0
    return TrialResult(row, scene)


def _verdict_message(verdict: PlacingVerdict) -> str:
    return (
        f"rests on {','.join(verdict.resting_on) or 'nothing'}, "
        f"turned {math.degrees(verdict.rotation):.1f} deg, "
        f"settled={verdict.settled}, clutter moved {verdict.clutter_moved * 100:.1f} cm"
        + (f", robot touched {','.join(sorted(verdict.collisions))}" if verdict.collisions else "")
    )
