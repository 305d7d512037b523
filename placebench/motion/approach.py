"""Module 4, ``approach``: driving the base to the found surface (the thesis's Algorithm 10).

``closest-point``: the surface point closest to the robot (KD-tree), a base goal at a stand-off
from it that leaves the arm room to work, facing the surface's centroid; the drive avoids the
obstacles the robot has seen (A* in the seen map) and is skipped when already close enough; the
head then looks at the surface.

How the base gets there is the robot's execution, not the thesis's choice of goal: it drives to
the goal's :func:`turning_point`, :data:`TURN_DISTANCE` short of it, keeping
:data:`CORNER_CLEARANCE` from what it has seen, and then straight in (:func:`drive_in`). Turning
at the stand-off itself, the square base's corners swept past the surface's edge and struck what
stood under it. Every leg also keeps the carried object and the arms beyond the base's square
clear of what was seen where it can (:func:`carried_check`; the legs' choice is
:func:`~placebench.motion.base_planner.drive_along`'s).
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
from placebench.motion.arm_sweep import ArmSweep
from placebench.motion.base_planner import (
    BasePathError,
    SweepsSeenError,
    drive_along,
    plan_base_path,
    sweeping_legs,
)
from placebench.motion.carried_sweep import CARRIED_MARGIN, CarriedCheck
from placebench.perception.surface import Surface
from placebench.perception.views import base_obstacles

if TYPE_CHECKING:
    from placebench.perception.context import StageContext
    from placebench.robot.interface import RobotInterface

#: Distance from the closest surface point to the base centre at the goal, metres.
STANDOFF = 0.45
#: Closer than this to the goal (and heading within 5 deg), the drive is skipped, metres.
SKIP_DISTANCE = 0.05
#: Clearance a base path keeps from every seen point, metres: less than the stand-off, so that
#: a stand-off goal can be reached.
PATH_CLEARANCE = STANDOFF - 0.05
#: How far from a stand-off goal (straight back from it) the base turns, metres. At the
#: stand-off (0.45 m from the edge) the square base's corners (0.47 m from its centre) sweep
#: past the edge when it turns, and the base struck the table's legs (``clutter`` level 12, the
#: ``clutter-aware`` stack: 13 of 16 collisions). So it turns this far out and drives straight in.
TURN_DISTANCE = 0.15
#: Clearance kept from what was seen on the way to a turning point, metres: the base's corners,
#: 0.47 m from its centre, and a margin (the default path clearance, 0.40 m, is for reaching a
#: stand-off goal; a base turning on the way at 0.40 m struck what it passed).
CORNER_CLEARANCE = 0.5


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


def already_at(here: PlanarPose, goal: PlanarPose) -> bool:
    """Whether the base is close enough to ``goal`` that the drive is skipped."""
    return here.distance_to(goal) < SKIP_DISTANCE and abs(here.yaw_error_to(goal)) < math.radians(5)


def drive_to(
    robot: RobotInterface,
    goal: PlanarPose,
    obstacles: NDArray[np.float64],
    radius: float = PATH_CLEARANCE,
    carried: CarriedCheck | None = None,
    refuse_sweeping: bool = False,
) -> None:
    """Plans a base path to ``goal`` around ``obstacles`` (shape (K, 2)) and drives it.

    Args:
        robot: The robot.
        goal: The base goal.
        obstacles: Seen obstacle points (x, y), shape (K, 2).
        radius: Clearance the path keeps from every point, metres (by default less than the
            stand-off, so that a stand-off goal can be reached).
        carried: The carried object's check, for the drive's legs
            (:func:`~placebench.motion.base_planner.drive_along`); None: not checked.
        refuse_sweeping: Refuse, before the base moves, a path with a leg that every way of
            driving sweeps through what was seen (else it is driven as planned).

    Raises:
        BasePathError: If no path exists in the seen map.
        SweepsSeenError: With ``refuse_sweeping``, if a leg sweeps what was seen.
    """
    path = plan_base_path(robot.base.pose(), goal, obstacles, robot_radius=radius)
    if refuse_sweeping and sweeping_legs(robot.base.pose(), path, obstacles, carried):
        raise SweepsSeenError(f"every way to ({goal.x:.2f}, {goal.y:.2f}) sweeps what was seen")
    drive_along(robot.base, path, obstacles, carried)


def carried_check(robot: RobotInterface, context: StageContext) -> CarriedCheck | None:
    """The carried object's check for a drive from here.

    The modelled object (``context.carried``) at the holding gripper's tool pose, and the arms
    beyond the base's square (:class:`~placebench.motion.arm_sweep.ArmSweep`), against every
    point seen; None where nothing is modelled.
    """
    if len(context.carried) == 0:
        return None
    tool = robot.arm(context.side).tool_pose()
    arms = ArmSweep(robot.joint_states(), context.seen, CARRIED_MARGIN)
    return CarriedCheck.of(context.carried, tool, robot.base.pose(), context.seen, arms)


def turning_point(pose: PlanarPose, distance: float = TURN_DISTANCE) -> PlanarPose:
    """``pose`` moved ``distance`` straight back (against its heading), the heading kept."""
    return PlanarPose(
        pose.x - distance * math.cos(pose.yaw), pose.y - distance * math.sin(pose.yaw), pose.yaw
    )


def drive_in(
    robot: RobotInterface,
    goal: PlanarPose,
    obstacles: NDArray[np.float64],
    direct: bool = False,
    carried: CarriedCheck | None = None,
    refuse_sweeping: bool = False,
) -> None:
    """Drives to ``goal``'s :func:`turning_point`, then the last :data:`TURN_DISTANCE` straight in.

    The way to the turning point keeps :data:`CORNER_CLEARANCE` from ``obstacles`` where it can,
    else the stand-off's clearance (:func:`drive_to`'s default); the way in from it is planned
    with the stand-off's clearance before the base moves, so a goal that clearance rules out is
    refused as it was by a plan straight to it.

    Args:
        robot: The robot.
        goal: The base goal (a stand-off goal, facing the surface).
        obstacles: Seen obstacle points (x, y), shape (K, 2).
        direct: Where no way to the turning point exists, plan straight to ``goal`` (turning
            on the way) instead of raising.
        carried: The carried object's check (:func:`carried_check`): the legs keep it clear of
            what was seen where they can; None: not checked.
        refuse_sweeping: Refuse the goal, before the base moves, where a leg of the way there
            sweeps what was seen however it is driven (:func:`drive_to`).

    Raises:
        BasePathError: If no way was found.
        SweepsSeenError: With ``refuse_sweeping``, if every way found sweeps what was seen.
    """
    back = turning_point(goal)
    way_in = plan_base_path(back, goal, obstacles, robot_radius=PATH_CLEARANCE)
    if refuse_sweeping and sweeping_legs(back, way_in, obstacles, carried):
        raise SweepsSeenError(f"the way in to ({goal.x:.2f}, {goal.y:.2f}) sweeps what was seen")
    try:
        try:
            drive_to(robot, back, obstacles, CORNER_CLEARANCE, carried, refuse_sweeping=refuse_sweeping)
        except BasePathError:  # no way with that much room (or only a sweeping one): the stand-off's
            drive_to(robot, back, obstacles, carried=carried, refuse_sweeping=refuse_sweeping)
    except BasePathError:
        if not direct:
            raise
        drive_to(robot, goal, obstacles, carried=carried, refuse_sweeping=refuse_sweeping)
        return
    drive_along(robot.base, way_in, obstacles, carried)


def drive_to_stand_off(
    robot: RobotInterface,
    goal: PlanarPose,
    obstacles: NDArray[np.float64],
    carried: CarriedCheck | None = None,
    refuse_sweeping: bool = False,
) -> bool:
    """Drives in to ``goal`` (:func:`drive_in`, planning straight to it as a last resort).

    The carried object is checked where ``carried`` is given.

    Returns:
        Whether the drive was skipped, the base already being there (:func:`already_at`).

    Raises:
        BasePathError: If no path exists in the seen map.
    """
    if already_at(robot.base.pose(), goal):
        return True
    drive_in(robot, goal, obstacles, direct=True, carried=carried, refuse_sweeping=refuse_sweeping)
    return False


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
        """Plans, drives in (avoiding seen obstacles) and looks at the surface (takes no views)."""
        goal = approach_goal(surface, robot.base.pose())
        carried = carried_check(robot, context)
        skipped = drive_to_stand_off(robot, goal, base_obstacles(context.seen), carried)
        return arrival(robot, goal, skipped, surface)
