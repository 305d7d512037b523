"""The floor the PR2's square base sweeps on a drive, and whether what was seen is clear of it.

The base controller drives position and heading at once (:class:`~placebench.robot.base.
BaseController`): on a leg that also turns, the base's corners, 0.47 m from its centre, swing out
beyond the 0.40 m a base path keeps from what was seen where it cannot keep more
(:data:`~placebench.motion.approach.PATH_CLEARANCE`), and they struck drums and ramps they passed
(``full`` 63, 75, 147; ``surfaces`` 64). :func:`leg_poses` predicts a leg's poses under the
controller's law (:func:`~placebench.robot.base.commanded_velocity`, integrated at the control
period); :func:`sweep_clear` checks the base's square at each of them against the seen points.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from placebench.constants import CONTROL_PERIOD, DRIVER
from placebench.geometry.pose import PlanarPose
from placebench.robot.base import commanded_velocity

#: Half the side of the base's square footprint (its slab, the widest part), metres.
BASE_HALF_SIDE = 0.334
#: Room the swept square keeps from every seen point (tracking error, unseen edges), metres.
SWEEP_MARGIN = 0.02
#: Longest leg simulated, seconds (a leg the controller has not finished by then is cut there).
MAX_LEG_TIME = 60.0


def leg_poses(start: PlanarPose, goal: PlanarPose, step: float = CONTROL_PERIOD) -> NDArray[np.float64]:
    """The base's poses on a drive from ``start`` to ``goal`` under the controller's law.

    Args:
        start: Where the drive starts.
        goal: The drive's goal.
        step: Time step of the prediction, seconds.

    Returns:
        The poses ``(x, y, yaw)``, shape (N, 3), metres and radians, from ``start`` to within the
        driver's tolerance of ``goal``.
    """
    here = start
    out = [(start.x, start.y, start.yaw)]
    for _ in range(int(MAX_LEG_TIME / step)):
        if here.distance_to(goal) < DRIVER.base_position and abs(here.yaw_error_to(goal)) < DRIVER.base_yaw:
            break
        vx, vy, w = commanded_velocity(here, goal)
        here = PlanarPose(here.x + vx * step, here.y + vy * step, here.yaw + w * step)
        out.append((here.x, here.y, here.yaw))
    return np.array(out)


def sweep_clear(
    poses: NDArray[np.float64], seen: cKDTree, half_side: float = BASE_HALF_SIDE, margin: float = SWEEP_MARGIN
) -> bool:
    """Whether the base's square, grown by ``margin``, misses every seen point at every pose.

    Args:
        poses: Base poses ``(x, y, yaw)``, shape (N, 3).
        seen: A tree of the seen obstacle points (x, y), metres.
        half_side: Half the square's side, metres.
        margin: Room kept, metres.
    """
    reach = half_side + margin
    near = seen.query_ball_point(poses[:, :2], reach * math.sqrt(2.0))
    for (x, y, yaw), idx in zip(poses, near, strict=True):
        if not idx:
            continue
        rel = seen.data[idx] - (x, y)
        c, s = math.cos(yaw), math.sin(yaw)
        u, v = rel[:, 0] * c + rel[:, 1] * s, -rel[:, 0] * s + rel[:, 1] * c
        if np.any((np.abs(u) < reach) & (np.abs(v) < reach)):
            return False
    return True
