"""Plug-ins that construct failure scenarios for the pipeline tests (one failure each)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from placebench.motion.approach import Approacher, ApproachResult, ClosestPointApproach
from placebench.motion.rrt import Planner
from placebench.perception.context import StageContext
from placebench.perception.multiview import MultiviewModeller, ScanResult
from placebench.perception.object_model import ObjectModel
from placebench.perception.ransac_surface import RansacSurfaceFinder
from placebench.perception.surface import Surface, SurfaceFinder, SurfaceSearch
from placebench.placing.handover import HandOver
from placebench.placing.place_config import PlaceConfig
from placebench.placing.regrasp import Ranking, Regrasp, Regrasper
from placebench.placing.site_selection import SiteSelector
from placebench.placing.thesis_placer import ThesisPlacer
from placebench.robot.interface import RobotInterface
from placebench.robot.names import Side
from placebench.stable_pose.bbox import BoundingBoxStablePose
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose, StablePoseAlgorithm, support_frame
from placebench.stable_pose.thesis import ThesisStablePose


class StayPut(Approacher):
    """Never drives: a table across the room stays out of the arm's reach."""

    name = "stay-put"

    def run(
        self, robot: RobotInterface, surface: Surface, context: StageContext, rng: np.random.Generator
    ) -> ApproachResult:
        return ApproachResult(robot.base.pose(), True, 0.0, 0.0, True)


def _let_go(robot: RobotInterface, side: Side) -> None:
    """Opens ``side``'s gripper and waits for the object to fall out."""
    robot.gripper(side).open()
    robot.wait(0.5)


class ClumsyModeller(MultiviewModeller):
    """Scans, then lets go of the object."""

    name = "clumsy"

    def run(self, robot: RobotInterface, side: Side, rng: np.random.Generator) -> ScanResult:
        result = super().run(robot, side, rng)
        _let_go(robot, side)
        return result


class ClumsyFinder(RansacSurfaceFinder):
    """``ransac``, then lets go of the object: the hand is empty when the search ends."""

    def run(self, robot: RobotInterface, context: StageContext, rng: np.random.Generator) -> SurfaceSearch:
        result = super().run(robot, context, rng)
        _let_go(robot, context.side)
        return result


class ClumsyApproach(ClosestPointApproach):
    """``closest-point``, then lets go of the object: the hand is empty when the base stops."""

    def run(
        self, robot: RobotInterface, surface: Surface, context: StageContext, rng: np.random.Generator
    ) -> ApproachResult:
        result = super().run(robot, surface, context, rng)
        _let_go(robot, context.side)
        return result


class ToppledPose(StablePoseAlgorithm):
    """The thesis's best face tilted by 35 deg: the object is set down on an edge and topples."""

    name = "toppled"

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        best = ThesisStablePose().compute(model, gripper)[0]
        axis = best.support_in_tool.rotation[:, 0]  # in the support plane
        tilt = math.radians(35.0)
        n = math.cos(tilt) * best.normal + math.sin(tilt) * np.cross(axis, best.normal)
        offset = -float((model.points @ n).min())  # the plane touches the lowest point (an edge)
        frame = support_frame(n, offset, best.com)
        return [StablePose(n, offset, best.polygon, best.com, 1.0, frame)]


class BrokenPose(StablePoseAlgorithm):
    """A plug-in with a bug."""

    name = "broken"

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        raise RuntimeError("this plug-in has a bug")


class NanPose(StablePoseAlgorithm):
    """Returns a stable pose made of NaN (an invalid output, never to be judged)."""

    name = "nan"

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        best = BoundingBoxStablePose().compute(model, GripperModel.none())[0]
        nan = np.full(3, np.nan)
        return [StablePose(nan, float("nan"), best.polygon, best.com, 1.0, best.support_in_tool)]


class RaisesOnSome(StablePoseAlgorithm):
    """The thesis's algorithm, but it raises on objects whose model is taller than it is wide.

    A crashing algorithm must not beat an honest one by leaving its hard cases out of the
    denominator.
    """

    name = "raises-on-some"

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        extent = np.ptp(model.points, axis=0)
        if extent.max() > 1.4 * np.median(extent):
            raise RuntimeError("elongated objects are not supported")
        return ThesisStablePose().compute(model, gripper)


class OnItsSide(StablePoseAlgorithm):
    """Always lays the object on a side of its bounding box parallel to its longest axis.

    A can ends up on its curved side: it does not roll when set down exactly, but it does under
    a real release's disturbance.
    """

    name = "on-its-side"

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        poses = BoundingBoxStablePose().compute(model, GripperModel.none())
        centred = model.points - model.points.mean(axis=0)
        axis = np.linalg.svd(centred, full_matrices=False)[2][0]  # the longest principal axis
        return sorted(poses, key=lambda p: abs(float(p.normal @ axis)))[:1]


class Hangs(StablePoseAlgorithm):
    """Never returns (a hang inside stage 2)."""

    name = "hangs"

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        import time

        while True:
            time.sleep(0.05)


class Segfaults(SurfaceFinder):
    """Kills its own process with SIGSEGV (a crash inside stage 3)."""

    name = "segfaults"

    def run(self, robot: RobotInterface, context: StageContext, rng: np.random.Generator) -> SurfaceSearch:
        import os
        import signal

        os.kill(os.getpid(), signal.SIGSEGV)
        raise AssertionError("unreachable")


class OneViewPlacer(ThesisPlacer):
    """The thesis's placer with one view of the surface instead of three.

    An irrelevant change for every other stage, and for the placer's own IK and planner draws.
    """

    name = "one-view"

    def __init__(self, site: SiteSelector | None = None, planner: Planner | None = None) -> None:
        super().__init__(site, planner, PlaceConfig(views=1))


#: What each walking plug-in could reach from what it was handed: ``{plug-in: [(path, object)]}``.
REACHED: dict[str, list[tuple[str, object]]] = {}


class WalkingPose(ThesisStablePose):
    """``thesis``, after walking everything it is handed (for the honesty test)."""

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        from tests.reach import reachable

        REACHED["stable_pose"] = reachable({"model": model, "gripper": gripper})
        return super().compute(model, gripper)


class WalkingFinder(RansacSurfaceFinder):
    """``ransac``, after walking everything it is handed."""

    def run(self, robot: RobotInterface, context: StageContext, rng: np.random.Generator) -> SurfaceSearch:
        from tests.reach import reachable

        REACHED["find_surface"] = reachable({"robot": robot, "context": context, "rng": rng})
        return super().run(robot, context, rng)


class WalkingRegrasp(HandOver):
    """``handover``, after walking everything it is handed (its ranking included)."""

    def run(self, robot, side, carry, model, poses, rank, rng):  # type: ignore[no-untyped-def]
        from tests.reach import reachable

        handed = {"robot": robot, "side": side, "carry": carry, "model": model, "poses": poses}
        REACHED["regrasp"] = reachable({**handed, "rank": rank})
        return super().run(robot, side, carry, model, poses, rank, rng)


class WalkingApproach(ClosestPointApproach):
    """``closest-point``, after walking everything it is handed."""

    def run(
        self, robot: RobotInterface, surface: Surface, context: StageContext, rng: np.random.Generator
    ) -> ApproachResult:
        from tests.reach import reachable

        REACHED["approach"] = reachable({"robot": robot, "surface": surface, "context": context})
        return super().run(robot, surface, context, rng)


class WalkingPlacer(ThesisPlacer):
    """The thesis's placer, after walking everything it is handed."""

    def run(self, robot, context, surface, pose, model, rng, alternatives=()):  # type: ignore[no-untyped-def]
        from tests.reach import reachable

        handed = {"robot": robot, "context": context, "surface": surface, "pose": pose, "model": model}
        REACHED["place"] = reachable({**handed, "alternatives": alternatives})
        return super().run(robot, context, surface, pose, model, rng, alternatives)


class StrictTransfer(ThesisPlacer):
    """The thesis's placer as it was before ``transfer_tolerance``: a sagging arm fails the transfer."""

    name = "strict-transfer"

    def __init__(self, site: SiteSelector | None = None, planner: Planner | None = None) -> None:
        super().__init__(site, planner, PlaceConfig(transfer_tolerance=0.0))


class DraggingRetreat(ThesisPlacer):
    """The thesis's placer before ``caught_force``: a finger that catches the object drags it away."""

    name = "dragging-retreat"

    def __init__(self, site: SiteSelector | None = None, planner: Planner | None = None) -> None:
        super().__init__(site, planner, PlaceConfig(caught_force=math.inf))


class SingleDescent(ThesisPlacer):
    """The thesis's placer before ``descent_rechecks``: one guarded descent, released where it stops."""

    name = "single-descent"

    def __init__(self, site: SiteSelector | None = None, planner: Planner | None = None) -> None:
        super().__init__(site, planner, PlaceConfig(descent_rechecks=0))


class SwingingDescent(ThesisPlacer):
    """The placer before the straight-descent check (``descent_stray``, ``descent_turn``).

    A pre-place pose on another branch of the arm than the release's is kept, and the descent
    between them swings the tool (``basic`` 125: a sugar box stopped 36 cm up on the swing).
    """

    name = "swinging-descent"
    rechecks = PlaceConfig().descent_rechecks

    def __init__(self, site: SiteSelector | None = None, planner: Planner | None = None) -> None:
        config = PlaceConfig(descent_rechecks=self.rechecks, descent_stray=math.inf, descent_turn=math.inf)
        super().__init__(site, planner, config)


class SwingingSingleDescent(SwingingDescent):
    """:class:`SwingingDescent` before ``descent_rechecks`` too: released where the swing stopped it."""

    name = "swinging-single-descent"
    rechecks = 0


class HandsToNobody(Regrasper):
    """Says the other gripper took the object, moving nothing (the other gripper holds nothing)."""

    def run(
        self,
        robot: RobotInterface,
        side: Side,
        carry: np.ndarray,
        model: ObjectModel,
        poses: Sequence[StablePose],
        rank: Ranking,
        rng: np.random.Generator,
    ) -> Regrasp:
        RANKED.append(len(rank(GripperModel.none())))
        return Regrasp(side.other, robot.arm(side.other).joint_positions(), True, "pretended")


#: How many poses each :class:`HandsToNobody` got from its ranking for no gripper.
RANKED: list[int] = []
