"""Approach ``room-around``: ``room``, looking from the other sides where it sees no room.

On a crowded table the robot sees from one side about a third of the top bare (``clutter``
level 12: 698 of 2,070 cells in trial 8), and only cells seen bare count as free: where the
object's footprint fits nowhere in what ``room`` has seen from the ``closest-point`` goal, it
reports the lack of room (``no_room``, 23 of 200 trials of ``best`` there). ``room-around`` then
drives in before the middle of each other edge of the outline in turn (:func:`edge_goals`,
nearest first, up to :data:`EXPLORE_EDGES`; an edge faced within :data:`SAME_SIDE` of the way the
base faces now is the side already seen), takes ``room``'s :data:`LOOKS` views from there, and
stops at the first from which room is seen: it stays if the room is in reach, else drives to the
best goal beside it as ``room`` does. Where the drive to an edge has no path it goes on to the
next; where no side shows room it stays before the last edge it reached.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.pose import PlanarPose
from placebench.motion.approach import drive_in, turning_point
from placebench.motion.base_planner import BasePathError
from placebench.motion.room_approach import RoomApproach, edge_goals, room_goals, room_in_reach
from placebench.perception.surface import Surface

if TYPE_CHECKING:
    from placebench.perception.context import StageContext
    from placebench.robot.interface import RobotInterface

#: Other edges of the outline looked from, at most.
EXPLORE_EDGES = 3
#: An edge goal facing within this of the base's heading is on the side already seen, radians.
SAME_SIDE = math.radians(45.0)


class RoomAroundApproach(RoomApproach):
    """``room``, looking over the surface from its other sides where no room is seen."""

    name = "room-around"

    def look_around(
        self,
        robot: RobotInterface,
        goal: PlanarPose,
        surface: Surface,
        context: StageContext,
        obstacles: NDArray[np.float64],
        rng: np.random.Generator,
    ) -> tuple[PlanarPose, Surface, list[PlanarPose]]:
        """Looks from before the other edges until room is seen (the module docstring).

        Returns:
            ``(goal, surface, goals)`` as :meth:`RoomApproach.look_around`.
        """
        here = robot.base.pose()
        others = [g for g in edge_goals(surface, here) if abs(g.yaw_error_to(here)) >= SAME_SIDE]
        for edge in others[:EXPLORE_EDGES]:
            robot.base.go_to(turning_point(robot.base.pose()))
            try:
                drive_in(robot, edge, obstacles)
            except BasePathError:
                robot.base.go_to(goal)  # back in where it was
                continue
            goal = edge
            surface = self.look_again(robot, surface, rng)
            if room_in_reach(surface, context.footprint, goal, context.side):
                return goal, surface, []
            goals = room_goals(surface, context.footprint, robot.base.pose(), context.side)
            if goals:
                return goal, surface, goals
        return goal, surface, []
