"""What the pipeline hands back: each stage's record, the products, and the surface search's context."""

from __future__ import annotations

import json
import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from placebench.motion.approach import ApproachResult
from placebench.outcomes import FailureReason, Stage
from placebench.perception.context import StageContext
from placebench.perception.multiview import ScanResult
from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface
from placebench.pipeline.product_facts import product_facts
from placebench.placing.placer import PlaceResult
from placebench.placing.recover import Recovery
from placebench.placing.regrasp import Regrasp
from placebench.robot.names import Side
from placebench.stable_pose.footprint import stage_footprint
from placebench.stable_pose.stable_pose import StablePose

logger = logging.getLogger(__name__)


#: Called after each stage that succeeded, with its product (the judge judges it there).
StageObserver = Callable[[Stage, Any], None]
#: Called as each stage starts.
StartObserver = Callable[[Stage], None]


@dataclass(frozen=True)
class StageRecord:
    """One stage's run.

    Attributes:
        stage: The stage.
        algorithm: The implementation's name ("" for the fixed stages).
        wall_time: Wall seconds.
        sim_time: Simulated seconds.
        success: Whether it produced its output.
        failure: Why not (None on success).
        message: What happened.
        judged: Whether a failed stage had first handed its product to the observer: a check
            after it failed (the hand found empty at the end of a search or a drive), so the
            stage's metric is its product's verdict and the failure is the trial's.
    """

    stage: Stage
    algorithm: str
    wall_time: float
    sim_time: float
    success: bool
    failure: FailureReason | None = None
    message: str = ""
    judged: bool = False


@dataclass(frozen=True)
class PipelineResult:
    """Everything the pipeline produced, and where it stopped.

    Attributes:
        records: The stages run, in order.
        scan: Module 1's scan (None if it failed); after a change of grip, the scan in the new
            gripper (None if that one failed).
        poses: Module 2's ranked candidates (for the grip the object is placed with; empty if
            that grip's scan or poses failed).
        regrasp: What the regrasp stage did (None before it ended).
        surface: Module 3's surface.
        approach: Module 4's result.
        place: Module 5's result: the release that is judged (after a pick-up, the one after
            it; None while the object is held again and not yet set down).
        recovery: What the recover stage did after the release (None before it ended).
        context: What stages 3-5 were handed (the side, the footprint, the points seen), as the
            place stage gets it (None before the surface search ended).
    """

    records: tuple[StageRecord, ...]
    scan: ScanResult | None = None
    poses: tuple[StablePose, ...] = ()
    regrasp: Regrasp | None = None
    surface: Surface | None = None
    approach: ApproachResult | None = None
    place: PlaceResult | None = None
    recovery: Recovery | None = None
    context: StageContext | None = None

    @property
    def pose(self) -> StablePose | None:
        """The stable pose used (the best-ranked candidate)."""
        return self.poses[0] if self.poses else None

    @property
    def place_surface(self) -> Surface | None:
        """The surface the place stage gets: the approach's update of it where it looked again."""
        if self.approach is not None and self.approach.surface is not None:
            return self.approach.surface
        return self.surface

    @property
    def failed(self) -> StageRecord | None:
        """The record of the stage that failed (None if every stage succeeded)."""
        return next((r for r in self.records if not r.success), None)

    @property
    def released(self) -> bool:
        """Whether the object was set down and let go."""
        return self.place is not None and self.place.released


def log_end(record: StageRecord, product: Any) -> None:
    """Logs how a stage ended: its product's key facts, or its failure."""
    took = f"{record.wall_time:.2f} s wall, {record.sim_time:.2f} s sim"
    if record.success:
        facts = product_facts(record.stage, product)
        logger.info("%s ended after %s: %s", record.stage.value, took, json.dumps(facts))
    else:
        reason = record.failure.value if record.failure else "?"
        logger.warning("%s failed after %s: %s: %s", record.stage.value, took, reason, record.message)


def first_context(side: Side, model: ObjectModel, poses: list[StablePose], fallbacks: int) -> StageContext:
    """The context the surface search starts from: the best pose's footprint, then ``fallbacks`` more.

    Args:
        side: The holding side.
        model: The modelled object (tool frame).
        poses: The ranked stable poses (at least one).
        fallbacks: How many lower-ranked poses the placer may fall back on
            (:attr:`Placer.pose_fallbacks <placebench.placing.placer.Placer.pose_fallbacks>`).
    """
    alternatives = tuple(stage_footprint(model, p) for p in poses[1 : 1 + fallbacks])
    carried = np.asarray(model.hull.vertices, dtype=float).copy()
    return StageContext(side, stage_footprint(model, poses[0]), alternatives=alternatives, carried=carried)
