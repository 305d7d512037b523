"""The floor the PR2's square base sweeps on a drive, and whether what was seen is clear of it.

The base controller drives position and heading at once (:class:`~placebench.robot.base.
BaseController`): on a leg that also turns, the base's corners, 0.47 m from its centre, swing out
beyond the 0.40 m a base path keeps from what was seen where it cannot keep more
(:data:`~placebench.motion.approach.PATH_CLEARANCE`), and they struck drums and ramps they passed
(``full`` 63, 75, 147; ``surfaces`` 64). :func:`leg_poses` predicts a leg's poses under the
controller's law (kinematically, at the control period); :func:`sweep_clear` checks the base's
square at each of them against the seen points.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from placebench.constants import CONTROL_PERIOD, DRIVER
from placebench.geometry.pose import PlanarPose, wrap_angle
from placebench.robot.base import BASE_GAIN
from placebench.robot.limits import BASE_MAX_ANGULAR_SPEED, BASE_MAX_LINEAR_SPEED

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
    x, y, yaw = start.x, start.y, start.yaw
    out = [(x, y, yaw)]
    for _ in range(int(MAX_LEG_TIME / step)):
        dx, dy = goal.x - x, goal.y - y
        dyaw = wrap_angle(goal.yaw - yaw)
        if math.hypot(dx, dy) < DRIVER.base_position and abs(dyaw) < DRIVER.base_yaw:
            break
        vx, vy = BASE_GAIN * dx, BASE_GAIN * dy
        speed = math.hypot(vx, vy)
        if speed > BASE_MAX_LINEAR_SPEED:
            vx, vy = vx * BASE_MAX_LINEAR_SPEED / speed, vy * BASE_MAX_LINEAR_SPEED / speed
        w = max(-BASE_MAX_ANGULAR_SPEED, min(BASE_MAX_ANGULAR_SPEED, BASE_GAIN * dyaw))
        x, y, yaw = x + vx * step, y + vy * step, yaw + w * step
        out.append((x, y, yaw))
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
