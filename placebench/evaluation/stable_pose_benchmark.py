"""The stable-pose benchmark (suite ``stable-pose``, robot-free judging).

For each object x input condition x algorithm: predict on the same model, set the object on a
horizontal plane in the best predicted pose with its lowest point touching, simulate, and judge
(settled, rotation drift < 10 deg). Also recorded: whether the predicted face is among the
ground-truth stable faces, and the time per call. Input conditions:

- ``perfect``: a model from the true mesh (surface samples), held in a sampled grasp;
- ``scan``: the full noisy 9-view scan of Module 1 in the ``basic`` table scene;
- ``partial``: a 3-view scan, so part of the object is never seen.

Every algorithm of a row group sees the identical model; seeds derive from (master seed,
"stable-pose", object index, condition).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np
import pandas as pd
import trimesh

from placebench.evaluation.held_object_scan import scan_held_object
from placebench.evaluation.stable_pose_judge import face_in_truth, judge_resting
from placebench.evaluation.statistics import wilson
from placebench.geometry.pose import Pose
from placebench.perception.multiview import MultiviewConfig
from placebench.perception.object_model import ObjectModel, ObjectModelError
from placebench.pipeline.catalog import STABLE_POSE
from placebench.robot.names import Side
from placebench.scene.grasp_sampler import GraspSamplingError, sample_grasp
from placebench.scene.ground_truth import stable_poses
from placebench.scene.object_definition import named_objects
from placebench.scene.physical_object import PhysicalObject, named_physical
from placebench.scene.scene_builder import (
    SceneGenerationError,
)
from placebench.seeding import trial_rng
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.oracle import OracleStablePose, OracleTruth

logger = logging.getLogger(__name__)

#: The thesis's acceptance target for stable poses.
STABLE_POSE_TARGET = 0.70
SUITE = "stable-pose"


class InputCondition(Enum):
    """How the model the algorithms see was obtained."""

    PERFECT = "perfect"
    SCAN = "scan"
    PARTIAL = "partial"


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


def perfect_input(obj: PhysicalObject, rng: np.random.Generator) -> ModelInput:
    """A model from the true mesh, held in a sampled grasp."""
    grasp = sample_grasp(obj.mesh, rng, com=obj.com)
    samples, _ = trimesh.sample.sample_surface(obj.mesh, 3000, seed=int(rng.integers(2**31)))
    pts = grasp.object_in_tool.transform_points(np.vstack([samples, obj.mesh.vertices]))
    model = ObjectModel.from_points(pts, Side.RIGHT)
    return ModelInput(model, GripperModel.for_gap(grasp.width), grasp.object_in_tool)


def scanned_input(name: str, index: int, master_seed: int, views: MultiviewConfig) -> ModelInput:
    """A model from a Module-1 scan of the object held in the ``basic`` table scene."""
    scan = scan_held_object(name, index, trial_rng(master_seed, SUITE, 1000 + index), master_seed, views)
    side = scan.scene.truth.side
    assert side is not None
    gap = scan.driver.gripper(side).gap()
    return ModelInput(scan.result.model, GripperModel.for_gap(gap), scan.object_in_tool)


def run_benchmark(
    objects: Sequence[str] | None = None,
    algorithms: Sequence[str] = ("thesis", "thesis-margin", "quasi-static", "ransac-plane", "bbox", "oracle"),
    conditions: Sequence[InputCondition] = tuple(InputCondition),
    master_seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> pd.DataFrame:
    """Runs the benchmark; returns the tidy table (one row per object x condition x algorithm)."""
    names = list(objects) if objects else sorted(named_objects())
    algos = {a: STABLE_POSE.create(a) for a in algorithms}
    rows: list[dict[str, Any]] = []
    for index, name in enumerate(names):
        obj = named_physical(name)
        truth = stable_poses(obj)
        for condition in conditions:
            rng = trial_rng(master_seed, SUITE, index * 10 + list(InputCondition).index(condition))
            base = {"object": name, "class": obj.object_class.value, "condition": condition.value}
            try:
                if condition is InputCondition.PERFECT:
                    inp = perfect_input(obj, rng)
                else:
                    cfg = (
                        MultiviewConfig()
                        if condition is InputCondition.SCAN
                        else MultiviewConfig(lateral=2, top=0, below=1)
                    )
                    inp = scanned_input(name, index, master_seed, cfg)
            except (ObjectModelError, SceneGenerationError, GraspSamplingError) as exc:
                stage = "object_model" if isinstance(exc, ObjectModelError) else "scene"
                for algo_key in algos:
                    rows.append(
                        {
                            **base,
                            "algorithm": algo_key,
                            "predicted": False,
                            "success": False,
                            "face_in_truth": False,
                            "failure_reason": f"{stage}: {exc}",
                        }
                    )
                continue
            for algo_name, algo in algos.items():
                if isinstance(algo, OracleStablePose):
                    algo.bind(OracleTruth(obj.mesh, inp.object_in_tool, obj.com, truth))
                t = time.perf_counter()
                poses = algo.compute(inp.model, inp.gripper)
                elapsed = time.perf_counter() - t
                row = {**base, "algorithm": algo_name, "time_ms": elapsed * 1000.0}
                if not poses:
                    rows.append(
                        {
                            **row,
                            "predicted": False,
                            "success": False,
                            "face_in_truth": False,
                            "failure_reason": "no_stable_pose",
                        }
                    )
                    continue
                # The outward normal of the predicted face, in the object's own frame.
                outward = inp.object_in_tool.rotation.T @ (-poses[0].normal)
                verdict = judge_resting(obj, outward, rng)
                rows.append(
                    {
                        **row,
                        "predicted": True,
                        "success": verdict.success,
                        "face_in_truth": face_in_truth(outward, truth),
                        "settled": verdict.settled,
                        "drift_deg": float(np.degrees(verdict.drift)),
                        "support_normal_x": float(outward[0]),
                        "support_normal_y": float(outward[1]),
                        "support_normal_z": float(outward[2]),
                        "failure_reason": _failure(verdict.success, verdict.settled),
                    }
                )
            if progress:
                progress(f"{name} [{condition.value}] done")
    return pd.DataFrame(rows)


def _failure(success: bool, settled: bool) -> str:
    if success:
        return ""
    return "wrong_pose" if settled else "unstable"


def summarize(table: pd.DataFrame) -> dict[str, Any]:
    """Success per algorithm overall, per class and per object, with Wilson 95 % intervals."""

    def metric(frame: pd.DataFrame) -> dict[str, Any]:
        r = wilson(int(frame["success"].sum()), len(frame))
        return {
            "successes": r.successes,
            "trials": r.trials,
            "rate": r.rate,
            "ci_low": r.ci_low,
            "ci_high": r.ci_high,
            "target": STABLE_POSE_TARGET,
            "met": bool(r.rate >= STABLE_POSE_TARGET),
        }

    groups = []
    for algo, frame in table.groupby("algorithm", sort=False):
        groups.append(
            {
                "algorithms": {"stable_pose": algo},
                "metrics": {"stable_pose": metric(frame)},
                "by_condition": {c: metric(f) for c, f in frame.groupby("condition", sort=False)},
                "by_class": {c: metric(f) for c, f in frame.groupby("class", sort=False)},
                "by_object": {o: metric(f) for o, f in frame.groupby("object", sort=False)},
                "face_in_truth_rate": float(frame["face_in_truth"].mean()),
                "median_time_ms": float(frame["time_ms"].median()) if "time_ms" in frame else None,
            }
        )
    return {"benchmark_version": 1, "suite": SUITE, "groups": groups}
