"""The placing pipeline: stages 0-5 run in order through plug-ins (README, "Module 5 and the pipeline").

Each stage is timed (wall and simulated seconds) and ends either with its product or with a named
:class:`~placebench.outcomes.FailureReason`, which ends the pipeline. An exception inside a
stage (a bug in a plug-in, a diverging simulation) is caught and recorded as ``error`` with the
stage it happened in: a failing trial is data, never a crash.
"""

from __future__ import annotations

import json
import logging
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.errors import DegenerateGeometryError
from placebench.motion.approach import Approacher, ApproachResult
from placebench.motion.base_planner import BasePathError
from placebench.motion.rrt import PlannerConfig
from placebench.outcomes import FailureReason, Stage, StageError
from placebench.perception.context import StageContext
from placebench.perception.multiview import ObjectModeller, ScanResult
from placebench.perception.object_model import ObjectDroppedError, ObjectModel, ObjectModelError
from placebench.perception.surface import (
    NoRoomError,
    Surface,
    SurfaceFinder,
    SurfaceNotFoundError,
    SurfaceSearch,
)
from placebench.pipeline.algorithms import Algorithms
from placebench.pipeline.catalog import (
    APPROACH,
    FIND_SURFACE,
    MODEL_OBJECT,
    PLACE,
    PLANNER,
    SITE,
    STABLE_POSE,
)
from placebench.pipeline.output_checks import (
    check_approach,
    check_place,
    check_scan,
    check_stable_poses,
    check_surface_search,
)
from placebench.pipeline.product_facts import product_facts
from placebench.placing.placer import Placer, PlaceResult
from placebench.robot.interface import RobotInterface
from placebench.robot.names import Side
from placebench.seeding import child_rng
from placebench.stable_pose.footprint import stage_footprint
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm, StablePoseError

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
    """

    stage: Stage
    algorithm: str
    wall_time: float
    sim_time: float
    success: bool
    failure: FailureReason | None = None
    message: str = ""


@dataclass(frozen=True)
class PipelineResult:
    """Everything the pipeline produced, and where it stopped.

    Attributes:
        records: The stages run, in order.
        scan: Module 1's scan (None if it failed).
        poses: Module 2's ranked candidates.
        surface: Module 3's surface.
        approach: Module 4's result.
        place: Module 5's result.
        context: What stages 3-5 were handed (the side, the footprint, the points seen), as the
            place stage gets it (None before the surface search ended).
    """

    records: tuple[StageRecord, ...]
    scan: ScanResult | None = None
    poses: tuple[StablePose, ...] = ()
    surface: Surface | None = None
    approach: ApproachResult | None = None
    place: PlaceResult | None = None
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


def _log_end(record: StageRecord, product: Any) -> None:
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


class Pipeline:
    """The thesis's program (``place2``): Modules 0-5 with the chosen plug-ins.

    Args:
        algorithms: The implementation of each plug-in point.
    """

    def __init__(self, algorithms: Algorithms | None = None) -> None:
        self.algorithms = (algorithms or Algorithms()).validate()
        a = self.algorithms
        self.model_object: ObjectModeller = MODEL_OBJECT.create(a.model_object)
        self.stable_pose: StablePoseAlgorithm = STABLE_POSE.create(a.stable_pose)
        self.find_surface: SurfaceFinder = FIND_SURFACE.create(a.find_surface)
        self.approach: Approacher = APPROACH.create(a.approach)
        sub: dict[str, Any] = {}
        if a.takes("site"):
            sub["site"] = SITE.create(a.site)
        if a.takes("planner"):
            sub["planner"] = PLANNER.get(a.planner)(PlannerConfig())
        self.place: Placer = PLACE.create(a.place, **sub)

    def run(
        self,
        robot: RobotInterface,
        side: Side,
        seed: np.random.SeedSequence,
        observer: StageObserver | None = None,
        on_start: StartObserver | None = None,
        stop_before: Stage | None = None,
    ) -> PipelineResult:
        """Runs every stage until one fails.

        Args:
            robot: The robot (the only thing the stages see).
            side: The gripper holding the object (the robot knows what it holds).
            seed: The trial's pipeline seed: each stage draws from its own child stream, keyed
                by the stage's name (:func:`placebench.seeding.child_rng`), so changing one stage
                leaves the others' draws as they were.
            observer: Called after each successful stage.
            on_start: Called as each stage starts (the runner records which stage is running,
                so a crash or a hang is charged to it).
            stop_before: Return before this stage starts (``Stage.PLACE``: the decision
                environment chooses the pose, site and roll itself, :mod:`placebench.env`).
        """
        records: list[StageRecord] = []
        products: dict[str, Any] = {}
        a = self.algorithms
        rngs = {s: child_rng(seed, s.value) for s in Stage}

        def stage(which: Stage, name: str, body: Callable[[], Any]) -> Any:
            if on_start is not None:
                on_start(which)
            robot.begin_stage(which.value)
            wall0, sim0 = time.perf_counter(), robot.time
            logger.info("%s started (%s) at sim %.2f s", which.value, name or "fixed stage", sim0)
            failure: FailureReason | None = None
            message = ""
            value = None
            try:
                value = body()
            except StageError as exc:
                failure, message = exc.reason, exc.message
            except Exception as exc:  # a plug-in's bug is recorded, not raised
                failure = FailureReason.ERROR
                message = (
                    f"{type(exc).__name__}: {exc} | "
                    + "".join(traceback.format_exception(exc, limit=-3)).replace("\n", " ")[-600:]
                )
                logger.error("%s raised", which.value, exc_info=True)
            records.append(
                StageRecord(
                    which,
                    name,
                    time.perf_counter() - wall0,
                    robot.time - sim0,
                    failure is None,
                    failure,
                    message,
                )
            )
            _log_end(records[-1], value)
            if failure is None and observer is not None:
                observer(which, value)
            return value if failure is None else None

        def result() -> PipelineResult:
            return PipelineResult(tuple(records), **products)

        # Stage 0: the robot holds the object, torso up, the other arm aside (the start keyframe).
        q_carry = stage(Stage.PREPARE, "", lambda: self._prepare(robot, side))
        if q_carry is None:
            return result()
        # Stage 1.
        scan = stage(
            Stage.MODEL_OBJECT,
            a.model_object,
            lambda: self._model(robot, side, rngs[Stage.MODEL_OBJECT], q_carry),
        )
        if scan is None:
            return result()
        products["scan"] = scan
        # Stage 2.
        poses = stage(Stage.STABLE_POSE, a.stable_pose, lambda: self._stable_pose(robot, side, scan.model))
        if poses is None:
            return result()
        products["poses"] = tuple(poses)
        # Stage 3.
        context = first_context(side, scan.model, poses, self.place.pose_fallbacks)
        search = stage(
            Stage.FIND_SURFACE,
            a.find_surface,
            lambda: self._find_surface(robot, context, rngs[Stage.FIND_SURFACE]),
        )
        if search is None:
            return result()
        surface = search.surface
        products["surface"] = surface
        context = context.with_seen(search.seen)
        products["context"] = context
        # Stage 4.
        approach = stage(
            Stage.APPROACH, a.approach, lambda: self._approach(robot, surface, context, rngs[Stage.APPROACH])
        )
        if approach is None:
            return result()
        products["approach"] = approach
        if approach.surface is not None:
            surface = approach.surface
        if stop_before is Stage.PLACE:
            return result()
        # Stage 5.
        holder: list[PlaceResult] = []
        place_rng = rngs[Stage.PLACE]
        stage(
            Stage.PLACE,
            a.place,
            lambda: self._place(robot, context, surface, poses, scan.model, place_rng, holder),
        )
        if holder:
            products["place"] = holder[0]
        return result()

    # -- the stages -------------------------------------------------------------------------------

    @staticmethod
    def _prepare(robot: RobotInterface, side: Side) -> NDArray[np.float64]:
        if not robot.gripper(side).state().in_contact:
            raise StageError(
                FailureReason.NOT_HOLDING, f"the {side.value} gripper holds nothing at the start"
            )
        return robot.arm(side).joint_positions()

    def _model(
        self, robot: RobotInterface, side: Side, rng: np.random.Generator, q_carry: NDArray[np.float64]
    ) -> ScanResult:
        try:
            scan = self.model_object.run(robot, side, rng)
        except ObjectDroppedError as exc:
            raise StageError(FailureReason.DROPPED_IN_TRANSIT, str(exc)) from None
        except ObjectModelError as exc:
            raise StageError(FailureReason.MODEL_FAILED, str(exc)) from None
        check_scan(scan)
        robot.arm(side).move_to(q_carry)  # back to carrying, close to the body
        if not robot.gripper(side).state().in_contact:
            raise StageError(FailureReason.DROPPED_IN_TRANSIT, "the object slipped out after the scan")
        return scan

    def _stable_pose(self, robot: RobotInterface, side: Side, model: ObjectModel) -> list[StablePose]:
        gripper = GripperModel.for_gap(robot.gripper(side).gap())
        try:
            poses = self.stable_pose.compute(model, gripper)
        except (StablePoseError, DegenerateGeometryError) as exc:
            raise StageError(FailureReason.NO_STABLE_POSE, str(exc)) from None
        check_stable_poses(poses)
        if not poses:
            raise StageError(
                FailureReason.NO_STABLE_POSE,
                f"{self.algorithms.stable_pose} found no stable pose the gripper spares",
            )
        return poses

    def _find_surface(
        self, robot: RobotInterface, context: StageContext, rng: np.random.Generator
    ) -> SurfaceSearch:
        try:
            found = self.find_surface.run(robot, context, rng)
        except NoRoomError as exc:
            raise StageError(FailureReason.NO_ROOM, str(exc)) from None
        except SurfaceNotFoundError as exc:
            raise StageError(FailureReason.SURFACE_NOT_FOUND, str(exc)) from None
        check_surface_search(found)
        return found

    def _approach(
        self,
        robot: RobotInterface,
        surface: Surface,
        context: StageContext,
        rng: np.random.Generator,
    ) -> ApproachResult:
        try:
            result = self.approach.run(robot, surface, context, rng)
        except BasePathError as exc:
            raise StageError(FailureReason.APPROACH_FAILED, str(exc)) from None
        check_approach(result)
        if not result.reached:
            raise StageError(
                FailureReason.APPROACH_FAILED,
                f"the base stopped {result.position_error:.3f} m / {np.degrees(result.yaw_error):.1f} deg "
                "from its goal",
            )
        return result

    def _place(
        self,
        robot: RobotInterface,
        context: StageContext,
        surface: Surface,
        poses: list[StablePose],
        model: ObjectModel,
        rng: np.random.Generator,
        holder: list[PlaceResult],
    ) -> PlaceResult:
        result = self.place.run(robot, context, surface, poses[0], model, rng, tuple(poses[1:]))
        check_place(result)
        holder.append(result)
        if not result.released:
            logger.info("place: %s", json.dumps(product_facts(Stage.PLACE, result)))
            assert result.failure is not None
            raise StageError(result.failure, result.message)
        return result
