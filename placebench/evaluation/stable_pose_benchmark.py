"""The stable-pose benchmark (suite ``stable-pose``, robot-free judging).

For each object x input condition x algorithm: predict on the same model, set the object on a
horizontal plane in the best predicted pose with its lowest point touching, simulate, and judge
(settled, rotation drift < 10 deg). Also recorded: whether the predicted face is among the
ground-truth stable faces, and the time per call. Input conditions:

- ``perfect``: a model from the true mesh (surface samples), held in a sampled grasp;
- ``scan``: the full noisy 9-view scan of Module 1 in the ``basic`` table scene;
- ``partial``: a 3-view scan, so part of the object is never seen.

Every algorithm of a row group sees the identical model and is judged with the identical draws;
seeds derive from (master seed, "stable-pose", the object's name, condition), so an object's rows
are the same in whatever list or set it is benchmarked.
"""

from __future__ import annotations

import functools
import logging
from collections.abc import Callable, Iterable, Iterator, Sequence
from enum import Enum
from typing import Any

import numpy as np
import pandas as pd
import trimesh

from placebench.config import ObjectSetKind
from placebench.constants import BENCHMARK_VERSION, THESIS_TARGETS
from placebench.evaluation.held_object_scan import scan_held_object
from placebench.evaluation.stable_pose_check import ModelInput, check_prediction
from placebench.evaluation.statistics import wilson
from placebench.perception.multiview import MultiviewConfig
from placebench.perception.object_model import ObjectModel, ObjectModelError
from placebench.pipeline.catalog import STABLE_POSE
from placebench.robot.names import Side
from placebench.scene.grasp_sampler import GraspSamplingError, sample_grasp
from placebench.scene.ground_truth import stable_poses
from placebench.scene.object_sets import object_pool
from placebench.scene.physical_object import PhysicalObject, named_physical
from placebench.scene.procedural_set import draw_procedural
from placebench.scene.trial_scene import SceneGenerationError
from placebench.seeding import Stream, child_rng, stable_key, stream_seed, trial_rng
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePoseAlgorithm

logger = logging.getLogger(__name__)

#: The thesis's target for the stable pose being right.
STABLE_POSE_TARGET = THESIS_TARGETS.stable_pose
SUITE = "stable-pose"
#: The seed stream of the procedural objects (``--set procedural``).
PROCEDURAL_SUITE = "stable-pose-procedural"
#: Procedural objects drawn by default.
PROCEDURAL_COUNT = 60
#: One object's rows and progress lines (:func:`object_rows`).
ObjectRows = tuple[list[dict[str, Any]], list[str]]


class InputCondition(Enum):
    """How the model the algorithms see was obtained."""

    PERFECT = "perfect"
    SCAN = "scan"
    PARTIAL = "partial"


def perfect_input(obj: PhysicalObject, rng: np.random.Generator) -> ModelInput:
    """A model from the true mesh, held in a sampled grasp."""
    grasp = sample_grasp(obj.mesh, rng, com=obj.com)
    samples, _ = trimesh.sample.sample_surface(obj.mesh, 3000, seed=int(rng.integers(2**31)))
    pts = grasp.object_in_tool.transform_points(np.vstack([samples, obj.mesh.vertices]))
    model = ObjectModel.from_points(pts, Side.RIGHT)
    return ModelInput(model, GripperModel.for_gap(grasp.width), grasp.object_in_tool)


def object_key(name: str) -> int:
    """An object's key in the benchmark's seeds: its name's, never its place in the list."""
    return stable_key(name)


def input_rng(master_seed: int, name: str, condition: InputCondition) -> np.random.Generator:
    """The generator of one object's input under one condition (grasp, surface samples, scan)."""
    return child_rng(stream_seed(master_seed, SUITE, object_key(name), Stream.PIPELINE), condition.value)


def judge_rng(master_seed: int, name: str, condition: InputCondition) -> np.random.Generator:
    """The judge's generator for one object and condition: every algorithm gets the same draws."""
    return child_rng(stream_seed(master_seed, SUITE, object_key(name), Stream.JUDGE), condition.value)


def scanned_input(
    name: str, master_seed: int, views: MultiviewConfig, condition: InputCondition = InputCondition.SCAN
) -> ModelInput:
    """A model from a Module-1 scan of the object held in the ``basic`` table scene.

    The scene is the ``basic`` suite's trial numbered by the object's key, so an object is held
    and scanned the same way whichever list or set it is benchmarked in.
    """
    rng = input_rng(master_seed, name, condition)
    scan = scan_held_object(name, object_key(name), rng, master_seed, views)
    side = scan.scene.truth.side
    assert side is not None
    gap = scan.driver.gripper(side).gap()
    return ModelInput(scan.result.model, GripperModel.for_gap(gap), scan.object_in_tool)


def run_benchmark(
    objects: Sequence[str] | None = None,
    algorithms: Sequence[str] | None = None,
    conditions: Sequence[InputCondition] = tuple(InputCondition),
    master_seed: int = 0,
    progress: Callable[[str], None] | None = None,
    object_set: ObjectSetKind = ObjectSetKind.ALL,
    count: int = PROCEDURAL_COUNT,
    map_objects: Callable[[Callable[[str], ObjectRows], Iterable[str]], Iterator[ObjectRows]] = map,
) -> pd.DataFrame:
    """Runs the benchmark; returns the tidy table (one row per object x condition x algorithm).

    Args:
        objects: Object names; every object of ``object_set`` if None.
        algorithms: The stable-pose plug-ins; every built-in (the catalog's order) if None.
        conditions: The input conditions.
        master_seed: Master seed.
        progress: Called with a line per object and condition done.
        object_set: The set when ``objects`` is None: ``all`` (the parametric set), ``real``
            (the scans), ``every`` or ``procedural``.
        count: How many procedural objects (``object_set`` procedural): object ``i`` is drawn
            from the seed (master seed, ``stable-pose-procedural``, ``i``).
        map_objects: Runs :func:`object_rows` over the names and yields the results in their
            order: ``map`` (here, one object after another), or a process pool's ``map``.
    """
    if objects:
        names = list(objects)
    elif object_set is ObjectSetKind.PROCEDURAL:
        names = [draw_procedural(trial_rng(master_seed, PROCEDURAL_SUITE, i)).name for i in range(count)]
    else:
        names = [d.name for d in object_pool(object_set)]
    chosen = tuple(STABLE_POSE.builtin_names() if algorithms is None else algorithms)
    task = functools.partial(
        object_rows, algorithms=chosen, conditions=tuple(conditions), master_seed=master_seed
    )
    rows: list[dict[str, Any]] = []
    for found, lines in map_objects(task, names):  # in the names' order, however they ran
        rows.extend(found)
        if progress:
            for line in lines:
                progress(line)
    return pd.DataFrame(rows)


@functools.cache
def _created(algorithms: tuple[str, ...]) -> dict[str, StablePoseAlgorithm]:
    """The plug-ins, made once per process."""
    return {a: STABLE_POSE.create(a) for a in algorithms}


def object_rows(
    name: str, algorithms: tuple[str, ...], conditions: Sequence[InputCondition], master_seed: int
) -> ObjectRows:
    """One object's rows (every condition x algorithm) and its progress lines.

    Depends on nothing but its arguments (the seeds come from the object's name), so objects can
    be benchmarked in any order or in parallel processes and give the same rows.
    """
    algos = _created(algorithms)
    rows: list[dict[str, Any]] = []
    done: list[str] = []
    obj = named_physical(name)
    truth = stable_poses(obj)
    for condition in conditions:
        base = {"object": name, "class": obj.object_class.value, "condition": condition.value}
        try:
            if condition is InputCondition.PERFECT:
                inp = perfect_input(obj, input_rng(master_seed, name, condition))
            else:
                cfg = (
                    MultiviewConfig()
                    if condition is InputCondition.SCAN
                    else MultiviewConfig(lateral=2, top=0, below=1)
                )
                inp = scanned_input(name, master_seed, cfg, condition)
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
            # Every algorithm is judged with the same draws (set-down yaw, release kick), from
            # a stream of its own: a row never depends on which other algorithms ran.
            check = check_prediction(algo, inp, obj, truth, judge_rng(master_seed, name, condition))
            row = {**base, "algorithm": algo_name, "time_ms": check.time_s * 1000.0}
            if check.outward is None:
                reason = check.failure.value if check.failure else ""
                failure = reason if not check.message or reason != "error" else f"error: {check.message}"
                rows.append(
                    {
                        **row,
                        "predicted": False,
                        "success": False,
                        "face_in_truth": False,
                        "failure_reason": failure,
                    }
                )
                continue
            rows.append(
                {
                    **row,
                    "predicted": True,
                    "success": check.success,
                    "face_in_truth": check.face_in_truth,
                    "settled": check.settled,
                    "drift_deg": float(np.degrees(check.drift)),
                    "support_normal_x": float(check.outward[0]),
                    "support_normal_y": float(check.outward[1]),
                    "support_normal_z": float(check.outward[2]),
                    "failure_reason": check.failure.value if check.failure else "",
                    "success_v1": check.success_v1,
                }
            )
        done.append(f"{name} [{condition.value}] done")
    return rows, done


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
                "version_1_rate": float(frame["success_v1"].fillna(False).astype(bool).mean())
                if "success_v1" in frame
                else None,
                "median_time_ms": float(frame["time_ms"].median()) if "time_ms" in frame else None,
            }
        )
    return {"benchmark_version": BENCHMARK_VERSION, "suite": SUITE, "groups": groups}
