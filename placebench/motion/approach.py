"""Module 4, ``approach``: driving the base to the found surface (the thesis's Algorithm 10).

``closest-point``: the surface point closest to the robot (KD-tree), a base goal at a stand-off
from it that leaves the arm room to work, facing the surface's centroid; the drive avoids the
obstacles the robot has seen (A* in the seen map) and is skipped when already close enough; the
head then looks at the surface.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from placebench.geometry.pose import PlanarPose
from placebench.motion.base_planner import drive_along, plan_base_path
from placebench.perception.surface import Surface

if TYPE_CHECKING:
    from placebench.perception.context import StageContext
    from placebench.robot.interface import RobotInterface

#: Distance from the closest surface point to the base centre at the goal, metres.
STANDOFF = 0.45
#: Closer than this to the goal (and heading within 5 deg), the drive is skipped, metres.
SKIP_DISTANCE = 0.05


@dataclass(frozen=True)
class ApproachResult:
    """Outcome of the approach.

    Attributes:
        goal: The planned base goal.
        reached: Whether the base reached it.
        position_error: Final distance to the goal, metres.
        yaw_error: Final heading error, radians.
        skipped: Whether the drive was skipped (already there).
        surface: The surface as the approach left it, where it looked again on the way (its
            free-space map updated; the place stage then works from it); None: unchanged.
    """

    goal: PlanarPose
    reached: bool
    position_error: float
    yaw_error: float
    skipped: bool
    surface: Surface | None = None


class Approacher(abc.ABC):
    """Plug-in point ``approach``."""

    name: ClassVar[str] = ""

    @abc.abstractmethod
    def run(
        self, robot: RobotInterface, surface: Surface, context: StageContext, rng: np.random.Generator
    ) -> ApproachResult:
        """Drives to a pose from which the surface can be worked on.

        Args:
            robot: The robot.
            surface: The found surface.
            context: The holding side, the held object's footprint in its chosen stable pose
                (grown for the fingers, support frame) and every point the robot has seen
                (world frame, ``context.seen``), for obstacle avoidance.
            rng: The stage's generator (sensor noise of any views taken on the way).
        """


def approach_goal(surface: Surface, here: PlanarPose, standoff: float = STANDOFF) -> PlanarPose:
    """The base goal: ``standoff`` from the closest surface point, facing the centroid."""
    pts = surface.points[:, :2]
    _, i = cKDTree(pts).query([here.x, here.y])
    closest = pts[int(i)]
    away = np.array([here.x, here.y]) - closest
    norm = float(np.linalg.norm(away))
    direction = away / norm if norm > 1e-9 else closest - surface.centroid[:2]
    direction /= max(float(np.linalg.norm(direction)), 1e-9)
    goal_xy = closest + standoff * direction
    to_center = surface.centroid[:2] - goal_xy
    return PlanarPose(float(goal_xy[0]), float(goal_xy[1]), math.atan2(to_center[1], to_center[0]))


def base_obstacles(seen: NDArray[np.float64]) -> NDArray[np.float64]:
    """The base planner's obstacles: the (x, y) of everything seen above the floor, shape (K, 2).

    The target surface's own top is among them; its points are within the stand-off anyway.
    """
    if len(seen) == 0:
        return np.zeros((0, 2))
    return seen[(seen[:, 2] > 0.05) & (seen[:, 2] < 2.0)][:, :2]


def already_at(here: PlanarPose, goal: PlanarPose) -> bool:
    """Whether the base is close enough to ``goal`` that the drive is skipped."""
    return here.distance_to(goal) < SKIP_DISTANCE and abs(here.yaw_error_to(goal)) < math.radians(5)


def drive_to(
    robot: RobotInterface, goal: PlanarPose, obstacles: NDArray[np.float64], radius: float = STANDOFF - 0.05
) -> None:
    """Plans a base path to ``goal`` around ``obstacles`` (shape (K, 2)) and drives it.

    Args:
        robot: The robot.
        goal: The base goal.
        obstacles: Seen obstacle points (x, y), shape (K, 2).
        radius: Clearance the path keeps from every point, metres (by default less than the
            stand-off, so that a stand-off goal can be reached).

    Raises:
        BasePathError: If no path exists in the seen map.
    """
    path = plan_base_path(robot.base.pose(), goal, obstacles, robot_radius=radius)
    drive_along(robot.base, path)


def arrival(
    robot: RobotInterface, goal: PlanarPose, skipped: bool, surface: Surface, updated: Surface | None = None
) -> ApproachResult:
    """Looks at the surface and reports how close the base came to ``goal``."""
    robot.head.look_at(surface.centroid)
    now = robot.base.pose()
    err = now.distance_to(goal)
    yaw = abs(now.yaw_error_to(goal))
    return ApproachResult(goal, err < 0.02 and yaw < math.radians(2.0), err, yaw, skipped, updated)


class ClosestPointApproach(Approacher):
    """Drive to a stand-off from the closest surface point, facing the centroid."""

    name = "closest-point"

    def run(
        self, robot: RobotInterface, surface: Surface, context: StageContext, rng: np.random.Generator
    ) -> ApproachResult:
        """Plans, drives (avoiding seen obstacles) and looks at the surface (takes no views)."""
        here = robot.base.pose()
        goal = approach_goal(surface, here)
        skipped = already_at(here, goal)
        if not skipped:
            drive_to(robot, goal, base_obstacles(context.seen))
        return arrival(robot, goal, skipped, surface)
