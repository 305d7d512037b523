"""Driving the base straight back from a surface, clear of what was seen (``recover=pick-up``).

Module 1 crops its views to a box round the gripper: scanned beside a table or in a shelf, the
furniture fills that box and the model takes it in (a banana modelled 49 cm wide). Before the
object picked up again is modelled, the base backs straight away from the surface, the longest of
:data:`DISTANCES` whose swept square (:func:`~placebench.motion.base_sweep.sweep_clear`) is clear
of every point seen behind the base; the approach then drives back.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from placebench.geometry.pose import PlanarPose
from placebench.motion.base_sweep import leg_poses, sweep_clear
from placebench.perception.views import base_obstacles

if TYPE_CHECKING:
    from placebench.robot.interface import RobotInterface

#: How far the base may back off, longest first, metres.
DISTANCES = (0.7, 0.5, 0.3)


def back_off(robot: RobotInterface, seen: NDArray[np.float64]) -> float:
    """Backs the base straight off (heading kept) as far as is clear; returns the distance, metres.

    Args:
        robot: The robot.
        seen: Every point seen, world frame, shape (N, 3).

    Returns:
        How far it drove back (0: no distance was clear, and it did not move).
    """
    start = robot.base.pose()
    heading = np.array([math.cos(start.yaw), math.sin(start.yaw)])
    obstacles = base_obstacles(seen)
    # Only what lies behind the base's centre: the surface it stands at (its top may reach over
    # the base, driven in under it) is in front, and the base moves away from it.
    obstacles = obstacles[(obstacles - (start.x, start.y)) @ heading < 0.0]
    tree = cKDTree(obstacles) if len(obstacles) else None
    for distance in DISTANCES:
        goal = PlanarPose(start.x - distance * heading[0], start.y - distance * heading[1], start.yaw)
        if tree is None or sweep_clear(leg_poses(start, goal), tree):
            robot.base.go_to(goal)
            return distance
    return 0.0
