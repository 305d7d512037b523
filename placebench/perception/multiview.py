"""Module 1, ``model_object``: scanning the held object with the head Kinect (Algorithm 1).

The other arm stays aside (at its home pose), the holding gripper is shown to the camera in several
wrist poses; each view is self-filtered, cut to a 0.40 m box around the gripper, voxel-downsampled,
moved into the tool frame and merged, and the merged cloud is cleaned of outliers. Before each
move the robot checks that what it has seen of the object so far stays clear of its own body along
the way, and skips a view that would swing the object into its forearm.
"""

from __future__ import annotations

import abc
import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.point_cloud import statistical_outlier_mask, voxel_downsample_indices
from placebench.geometry.point_select import within_cube
from placebench.perception.object_model import ObjectDroppedError, ObjectModel, ObjectModelError
from placebench.perception.scan_clearance import move_clearance
from placebench.perception.self_filter import DEFAULT_PADDING, RobotSelfModel, self_filter_mask
from placebench.perception.view_poses import SHOW_POSITION, scan_views
from placebench.robot.kinect import DepthMode
from placebench.robot.names import Side

if TYPE_CHECKING:
    from placebench.robot.interface import RobotInterface

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class ScanResult:
    """A scan: the model and how long it took.

    Attributes:
        model: The object model.
        duration: Simulated seconds the scan took.
        skipped_views: Views left out because the move would have swung the object seen so far
            into the robot's own body.
    """

    model: ObjectModel
    duration: float
    skipped_views: tuple[str, ...] = ()


@dataclass(frozen=True)
class MultiviewConfig:
    """Parameters of the scan (the thesis's defaults where it gives them).

    Attributes:
        lateral: Views turned about the approach axis.
        top: Views of the object's tip.
        below: Tilted views from below.
        padding: Self-filter padding, metres.
        crop: Edge of the box kept around the gripper, metres.
        view_voxel: Voxel size per view (keeps about 2 % of a view's points), metres.
        merged_voxel: Voxel size of the merged model, metres.
        speed_scale: Fraction of the joint velocity limits used between views: the PR2's full
            speed, each move ramped from and to rest (:data:`~placebench.robot.trajectory.SPEED_RAMP`).
            It was 0.3, with moves that jumped to speed: 7 of a trial's 40 simulated seconds
            longer, and no better placed (README, issue 23).
        clearance: Smallest distance the object seen so far must keep from the robot's body
            (the holding gripper excepted) along each move to a view, metres; a view whose move
            comes closer is skipped (:mod:`~placebench.perception.scan_clearance`). Below the
            self-filter's padding, which every kept point already clears; 0 disables the check.
    """

    lateral: int = 4
    top: int = 1
    below: int = 4
    padding: float = DEFAULT_PADDING
    crop: float = 0.40
    view_voxel: float = 0.003
    merged_voxel: float = 0.003
    speed_scale: float = 1.0
    clearance: float = 0.005
    show_position: tuple[float, float, float] = field(
        default=(float(SHOW_POSITION[0]), float(SHOW_POSITION[1]), float(SHOW_POSITION[2]))
    )


class ObjectModeller(abc.ABC):
    """Plug-in point ``model_object``: build an :class:`ObjectModel` of the held object."""

    name: ClassVar[str] = ""

    @abc.abstractmethod
    def run(self, robot: RobotInterface, side: Side, rng: np.random.Generator) -> ScanResult:
        """Scans the object held by ``side``'s gripper.

        Raises:
            ObjectModelError: If no usable model results.
        """


class MultiviewModeller(ObjectModeller):
    """The thesis's multi-view scan of the held object."""

    name = "multiview"

    def __init__(self, config: MultiviewConfig | None = None) -> None:
        self.config = config or MultiviewConfig()
        self._robot = RobotSelfModel()

    def run(self, robot: RobotInterface, side: Side, rng: np.random.Generator) -> ScanResult:
        """Scans the held object (see the module docstring)."""
        cfg = self.config
        t0 = robot.time
        self._robot.update(robot.joint_states())
        arm = robot.arm(side)
        views = scan_views(
            self._robot,
            side,
            arm.joint_positions(),
            np.asarray(cfg.show_position),
            cfg.lateral,
            cfg.top,
            cfg.below,
        )
        if not views:
            raise ObjectModelError(f"the {side.value} arm can reach none of the scanning views")
        merged: list[NDArray[np.float64]] = []
        skipped: list[str] = []
        for view in views:
            if merged and cfg.clearance > 0:
                self._robot.update(robot.joint_states())
                seen = np.vstack(merged)
                gap = move_clearance(
                    self._robot, side, arm.joint_positions(), view.joints, seen, limit=cfg.clearance
                )
                if gap < cfg.clearance:
                    logger.debug("view %s skipped: the object would pass %.3f m from the arm", view.name, gap)
                    skipped.append(view.name)
                    continue
            arm.move_to(view.joints, speed_scale=cfg.speed_scale)
            tool = arm.tool_pose()
            robot.head.look_at(tool.position)
            robot.wait(0.2)  # let the arm and head come to rest
            frame = robot.capture(DepthMode.NEAR)
            pts, _ = frame.world_points()
            tool = arm.tool_pose()
            pts = pts[within_cube(pts, tool.position, cfg.crop / 2.0)]
            self._robot.update(robot.joint_states())
            pts = pts[self_filter_mask(self._robot, pts, cfg.padding)]
            if len(pts) == 0:
                logger.debug("view %s: no object points", view.name)
                continue
            sel = voxel_downsample_indices(pts, cfg.view_voxel)
            merged.append(tool.inverse().transform_points(pts[sel]))
            if not robot.gripper(side).state().in_contact:
                raise ObjectDroppedError(
                    f"the {side.value} gripper lost contact with the object during view {view.name} "
                    "(dropped in transit)"
                )
        if not merged:
            raise ObjectModelError("no view saw anything but the robot: nothing to model")
        points = np.vstack(merged)
        points = points[voxel_downsample_indices(points, cfg.merged_voxel)]
        points = points[statistical_outlier_mask(points, k=12, std_ratio=2.5)]
        model = ObjectModel.from_points(points, side, views=len(views) - len(skipped))
        return ScanResult(model, robot.time - t0, tuple(skipped))
