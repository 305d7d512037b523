"""Judging each stage of a trial as it ends, so that a crash later loses nothing already judged.

Benchmark version 2's denominators: a stage's metric counts every trial in which that stage
started. Its success is judged the moment the stage returns (:meth:`StageJudge.succeeded`); a
named failure, an error, a timeout or an invalid output of the stage is a failure of its metric
(:meth:`StageJudge.failed`), and a trial whose process dies while a stage runs is charged to that
stage by the runner (:func:`placebench.runner.trial_spec.error_row`). The partial row goes to
the runner as each stage starts (``on_progress``), so what was judged before a crash survives it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from placebench.evaluation.stable_pose_judge import judge_resting, judge_resting_v1
from placebench.evaluation.surface_metrics import judge_surface
from placebench.evaluation.trial_row import STAGE_METRIC, RowBuilder
from placebench.evaluation.trial_world import TrialWorld
from placebench.geometry.pose import Pose
from placebench.outcomes import FailureReason, Stage
from placebench.perception.multiview import ScanResult
from placebench.perception.surface import SurfaceSearch
from placebench.pipeline.pipeline import StageRecord
from placebench.scene.ground_truth import stable_poses
from placebench.seeding import child_rng
from placebench.stable_pose.oracle import OracleStablePose, OracleTruth
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm

#: Called as each stage starts with the stage and the row so far (the runner keeps the last).
ProgressHook = Callable[[Stage, dict[str, Any]], None]

#: Stages run again after the recover stage took the object again, whose metrics stay their first
#: run's: the second time, the surface had chosen the object's face.
_FIRST_RUN_ONLY = (Stage.MODEL_OBJECT, Stage.STABLE_POSE, Stage.APPROACH)

#: Failures of ``find_surface`` that are answers ("nothing here"), judged like any answer.
_ANSWERS = (FailureReason.SURFACE_NOT_FOUND, FailureReason.NO_ROOM)


class StageJudge:
    """Writes each stage's metric into ``row`` as the pipeline runs.

    Args:
        row: The trial's row.
        world: The trial's world (the judge reads its truth).
        judge_seed: The trial's judge seed (``Stream.JUDGE``).
        stable_pose: The stable-pose plug-in (an oracle is bound to the truth here).
        on_progress: Called as each stage starts.
    """

    def __init__(
        self,
        row: RowBuilder,
        world: TrialWorld,
        judge_seed: np.random.SeedSequence,
        stable_pose: StablePoseAlgorithm,
        on_progress: ProgressHook | None = None,
    ) -> None:
        self.row = row
        self.world = world
        self._seed = judge_seed
        self._stable_pose = stable_pose
        self._progress = on_progress
        #: The held object's true pose in the tool frame when it was modelled (truth).
        self.object_in_tool: Pose | None = None
        #: The true surface the found one matched (None if none).
        self.surface_body: str | None = None
        #: The gripper holding the object (it changes where the object is handed over).
        self.side = world.side
        #: Whether the recover stage took the object again: Modules 1, 2 (and 4) then run once
        #: more, but their metrics stay their first run's (:data:`_FIRST_RUN_ONLY`).
        self.picked_up = False

    def started(self, stage: Stage) -> None:
        """Tells the runner which stage runs, with the row so far."""
        if self._progress is not None:
            self._progress(stage, self.row.freeze().as_dict())

    def succeeded(self, stage: Stage, product: Any) -> None:
        """Judges a stage's product (the pipeline calls this after each stage that succeeded)."""
        if stage is Stage.MODEL_OBJECT:
            self._modelled(product)
        elif stage is Stage.STABLE_POSE and not self.picked_up:
            self._predicted(product[0])
        elif stage is Stage.REGRASP:
            self.side = product.side
            self.row["handed_over"] = bool(product.handed_over)
        elif stage is Stage.FIND_SURFACE:
            self._found(product)
        elif stage is Stage.APPROACH and not self.picked_up:
            self.row["base_approach"] = bool(product.reached)
        elif stage is Stage.RECOVER:
            self.picked_up = bool(product.picked_up)
            self.row["picked_up"] = self.picked_up
            if product.as_planned is not None:
                self.row["placed_as_planned"] = bool(product.as_planned)
            self.row["recovery"] = product.message

    def failed(self, record: StageRecord) -> None:
        """A stage ended with a failure: its metric is False (a surface search's "none" is judged).

        A stage that ended with its product and then found the hand empty (``record.judged``)
        keeps its product's verdict: the search found the surface, or the base reached its goal,
        and the trial fails there with ``dropped_in_transit``.
        """
        if record.stage is Stage.RECOVER:
            self.row["recovery"] = f"{record.failure.value if record.failure else ''}: {record.message}"[:300]
        metric = STAGE_METRIC.get(record.stage)
        if metric is None or (self.picked_up and record.stage in _FIRST_RUN_ONLY):
            return
        if record.judged:  # its product was judged; the hand was found empty after it
            return
        if record.stage is Stage.FIND_SURFACE and record.failure in _ANSWERS:
            self._found(None)
            return
        self.row[metric.value] = False

    def _modelled(self, scan: ScanResult) -> None:
        self.object_in_tool = self.world.object_in_tool(self.side)
        if self.picked_up:
            return
        self.row["object_model"] = True
        self.row["model_points"] = len(scan.model.points)
        self.row["scan_views_skipped"] = len(scan.skipped_views)
        held = self.world.scene.held
        if isinstance(self._stable_pose, OracleStablePose) and held is not None:
            self._stable_pose.bind(OracleTruth(held.mesh, self.object_in_tool, held.com, stable_poses(held)))

    def _predicted(self, pose: StablePose) -> None:
        held = self.world.scene.held
        assert held is not None
        assert self.object_in_tool is not None
        outward = self.object_in_tool.rotation.T @ (-pose.normal)
        self.row.update({f"support_normal_{a}": float(v) for a, v in zip("xyz", outward, strict=True)})
        resting = judge_resting(held, outward, child_rng(self._seed, "stable_pose"))
        self.row["stable_pose"] = resting.success
        self.row["stable_pose_drift_deg"] = math.degrees(resting.drift)
        self.row["stable_pose_v1"] = judge_resting_v1(
            held, outward, child_rng(self._seed, "stable_pose_v1")
        ).success

    def _found(self, search: SurfaceSearch | None) -> None:
        verdict = judge_surface(search.surface if search is not None else None, self.world.scene.truth)
        self.row["surface_detection"] = verdict.success
        if verdict.height_error is not None:
            self.row["surface_height_error"] = verdict.height_error
        self.surface_body = verdict.matched
