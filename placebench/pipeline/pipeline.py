"""The placing pipeline: stages 0-5 run in order through plug-ins (README, "Module 5 and the pipeline").

Each stage is timed (wall and simulated seconds) and ends either with its product or with a named
:class:`~placebench.outcomes.FailureReason`, which ends the pipeline. An exception inside a
stage (a bug in a plug-in, a diverging simulation) is caught and recorded as ``error`` with the
stage it happened in: a failing trial is data, never a crash
(:class:`~placebench.pipeline.stage_runner.StageRunner`).
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable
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
    RECOVER,
    REGRASP,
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
from placebench.pipeline.pipeline_result import (
    PipelineResult,
    StageObserver,
    StageRecord,
    StartObserver,
    first_context,
)
from placebench.pipeline.product_facts import product_facts
from placebench.pipeline.stage_runner import StageRunner
from placebench.placing.placer import Placer, PlaceResult
from placebench.placing.recover import Recoverer, Recovery, rested_first
from placebench.placing.regrasp import Regrasp, Regrasper
from placebench.robot.interface import RobotInterface
from placebench.robot.names import Side
from placebench.seeding import child_rng
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm, StablePoseError

logger = logging.getLogger(__name__)

__all__ = ["Pipeline", "PipelineResult", "StageObserver", "StageRecord", "StartObserver", "first_context"]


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
        self.regrasp: Regrasper = REGRASP.create(a.regrasp)
        self.approach: Approacher = APPROACH.create(a.approach)
        sub: dict[str, Any] = {}
        if a.takes("site"):
            sub["site"] = SITE.create(a.site)
        if a.takes("planner"):
            sub["planner"] = PLANNER.get(a.planner)(PlannerConfig())
        self.place: Placer = PLACE.create(a.place, **sub)
        self.recover: Recoverer = RECOVER.create(a.recover)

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
                environment chooses the pose, site and roll itself, :mod:`placebench.env`). The
                result is then the stages before it, none of them failed.
        """
        products: dict[str, Any] = {}
        a = self.algorithms
        rngs = {s: child_rng(seed, s.value) for s in Stage}
        runner = StageRunner(robot, observer, on_start, stop_before)
        stage = runner.run

        def result() -> PipelineResult:
            return PipelineResult(tuple(runner.records), **products)

        # Stage 0: the robot holds the object, torso up, the other arm aside (the start keyframe).
        q_carry = stage(Stage.PREPARE, "", lambda: self._prepare(robot, side))
        if q_carry is None:
            return result()

        def modelled(holder: Side, carry: NDArray[np.float64]) -> tuple[ScanResult, list[StablePose]] | None:
            """Stages 1 and 2 with ``holder`` holding the object (their products kept).

            A second call (after a change of grip) first forgets the first grip's scan and poses:
            they describe the object in a gripper that no longer holds it.
            """
            products.pop("scan", None)
            products.pop("poses", None)
            scan = stage(
                Stage.MODEL_OBJECT,
                a.model_object,
                lambda: self._model(robot, holder, rngs[Stage.MODEL_OBJECT], carry),
            )
            if scan is None:
                return None
            products["scan"] = scan
            poses = stage(
                Stage.STABLE_POSE, a.stable_pose, lambda: self._stable_pose(robot, holder, scan.model)
            )
            if poses is None:
                return None
            products["poses"] = tuple(poses)
            return scan, poses

        # Stages 1 and 2.
        found = modelled(side, q_carry)
        if found is None:
            return result()
        scan, poses = found
        # Between 2 and 3: keep the grip, or change it and model the object again in the new one.
        regrasp: Regrasp | None = stage(
            Stage.REGRASP,
            a.regrasp,
            lambda: self._regrasp(robot, side, q_carry, scan.model, poses, rngs[Stage.REGRASP]),
        )
        if regrasp is None:
            return result()
        products["regrasp"] = regrasp
        if regrasp.side is not side:
            side = regrasp.side
            found = modelled(side, regrasp.carry)
            if found is None:
                return result()
            scan, poses = found
        # Stage 3.
        context = first_context(side, scan.model, poses, self.place.pose_fallbacks)
        search = stage(
            Stage.FIND_SURFACE,
            a.find_surface,
            lambda: self._find_surface(robot, context, rngs[Stage.FIND_SURFACE]),
            self._holding(robot, side, "surface search"),
        )
        if search is None:
            return result()
        surface = search.surface
        products["surface"] = surface
        context = context.with_seen(search.seen)
        products["context"] = context
        # Stage 4.
        approach = stage(
            Stage.APPROACH,
            a.approach,
            lambda: self._approach(robot, surface, context, rngs[Stage.APPROACH]),
            self._holding(robot, side, "drive"),
        )
        if approach is None:
            return result()
        products["approach"] = approach
        if approach.surface is not None:
            surface = approach.surface

        # Stage 5, then a look at what was set down: where it is taken again, 1, 2 and 5 once more.
        def placed(context: StageContext, poses: list[StablePose], model: ObjectModel) -> PlaceResult | None:
            holder: list[PlaceResult] = []
            rng = rngs[Stage.PLACE]
            stage(
                Stage.PLACE, a.place, lambda: self._place(robot, context, surface, poses, model, rng, holder)
            )
            if holder:
                products["place"] = holder[0]
            return holder[0] if holder and holder[0].released else None

        place = placed(context, poses, scan.model)
        if place is None:
            return result()
        recovery: Recovery | None = stage(
            Stage.RECOVER,
            a.recover,
            lambda: self.recover.run(robot, context, surface, place, scan.model, rngs[Stage.RECOVER]),
        )
        if recovery is None:  # it failed: the trial ends there, its object perhaps moved
            del products["place"]
            return result()
        products["recovery"] = recovery
        if not recovery.picked_up:
            return result()
        del products["place"]  # held again: that release is not the one judged
        found = modelled(side, recovery.carry)
        if found is None:
            return result()
        scan, poses = found
        poses = rested_first(poses, recovery.rested_on)
        context = first_context(side, scan.model, poses, self.place.pose_fallbacks).with_seen(context.seen)
        products["context"] = context
        if recovery.moved_base:
            approach = stage(
                Stage.APPROACH,
                a.approach,
                lambda: self._approach(robot, surface, context, rngs[Stage.APPROACH]),
                self._holding(robot, side, "drive"),
            )
            if approach is None:
                return result()
            products["approach"] = approach
            surface = approach.surface if approach.surface is not None else surface
        placed(context, poses, scan.model)
        return result()

    # -- the stages -------------------------------------------------------------------------------

    @staticmethod
    def _holding(robot: RobotInterface, side: Side, what: str) -> Callable[[], None]:
        """The check after a stage that carries the object: both pads still feel it.

        A grip that creeps open on the way back from the scan, during the search or during the
        drive is that stage's failure (``dropped_in_transit``), not the next stage's, which would
        find the hand empty.
        """

        def check() -> None:
            if not robot.gripper(side).state().in_contact:
                raise StageError(
                    FailureReason.DROPPED_IN_TRANSIT,
                    f"the {side.value} gripper lost the object during the {what}",
                )

        return check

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
        self._holding(robot, side, "way back from the scan")()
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

    def _regrasp(
        self,
        robot: RobotInterface,
        side: Side,
        carry: NDArray[np.float64],
        model: ObjectModel,
        poses: list[StablePose],
        rng: np.random.Generator,
    ) -> Regrasp:
        def rank(gripper: GripperModel) -> list[StablePose]:
            try:
                return self.stable_pose.compute(model, gripper)
            except (StablePoseError, DegenerateGeometryError):
                return []

        try:
            return self.regrasp.run(robot, side, carry, model, poses, rank, rng)
        except ObjectDroppedError as exc:
            raise StageError(FailureReason.DROPPED_IN_TRANSIT, str(exc)) from None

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
