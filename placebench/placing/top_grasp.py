"""Grasps from above on an object standing on a surface, drawn on its seen points.

The gripper comes straight down (the tool's x axis along the surface's downward normal) and
closes across the object (its y axis) in :data:`ANGLES` horizontal directions. For each, the
fingers come down in the vertical slab through the cluster's middle that the pads sweep; the
gripper opens :data:`OPENING` wider than what the slab holds above the fingertips, which stop
between :data:`TIP_LOWEST` above the plane and half the object's height. Narrow slabs are tried
first (a grip across the object's narrow side holds it nearest its middle); slabs narrower than
:data:`MIN_WIDTH` (a rim, a rod) or too wide for the gripper are left out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.pose import Pose
from placebench.geometry.ransac import Plane
from placebench.robot.limits import GRIPPER_GAP_RANGE

#: Horizontal closing directions tried (over half a turn).
ANGLES = 12
#: Half the width of the pads across the closing direction, metres, and the room kept beside
#: them: points this close to the slab's middle plane are swept by the fingers coming down.
PAD_HALF_WIDTH = 0.011
SLAB_ROOM = 0.01
#: The tool point (between the pads) lies this far behind the fingertips, metres.
TIP_TO_TOOL = 0.0225
#: Lowest the fingertips come above the plane, metres.
TIP_LOWEST = 0.012
#: Room under the object's half height the fingertips keep, metres.
BELOW_MIDDLE = 0.005
#: The gripper opens this much wider than the slab, metres (1 cm each side).
OPENING = 0.02
#: Narrowest slab closed on, metres.
MIN_WIDTH = 0.015
#: How far the approach may lean from straight down, away from the robot, radians: an arm at
#: the far side of its reach cannot point its gripper straight down.
TILTS = (0.0, math.radians(25.0), math.radians(45.0))
#: Slabs (narrowest first) whose grasps are tried at every tilt before the next ones.
SLABS_PER_ROUND = 2


@dataclass(frozen=True)
class TopGrasp:
    """A grasp from above.

    Attributes:
        tool: The tool pose at the grasp, world frame.
        width: Width of the slab the pads close on, metres.
        gap: The finger gap to come down with, metres.
    """

    tool: Pose
    width: float
    gap: float


def _frame(approach: NDArray[np.float64], across: NDArray[np.float64], at: NDArray[np.float64]) -> Pose:
    rotation = np.column_stack([approach, across, np.cross(approach, across)])
    return Pose.from_matrix(at, rotation)


def top_grasps(points: NDArray[np.float64], plane: Plane, away: NDArray[np.float64]) -> list[TopGrasp]:
    """Grasps from above on ``points`` (one object's, world frame, shape (N, 3)), best first.

    Args:
        points: The object's seen points.
        plane: The surface's plane (its normal up).
        away: A horizontal direction away from the robot, shape (3,): where the approach leans
            (:data:`TILTS`), it leans this way.

    Returns:
        For each usable slab, its grasps at every tilt with the palm either way round; the
        narrowest :data:`SLABS_PER_ROUND` slabs first, straight down first within them.
    """
    up = plane.normal / np.linalg.norm(plane.normal)
    height = plane.distances(points)
    top = float(np.percentile(height, 95))
    tip = max(TIP_LOWEST, min(0.5 * top - BELOW_MIDDLE, top - TIP_TO_TOOL))
    swept = points[height > tip]
    if len(swept) == 0:
        return []
    base = np.cross(up, [1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 1.0, 0.0])
    base /= np.linalg.norm(base)
    ortho = np.cross(up, base)
    found: list[
        tuple[float, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float, float]
    ] = []
    for k in range(ANGLES):
        theta = math.pi * k / ANGLES
        across = math.cos(theta) * base + math.sin(theta) * ortho
        along = np.cross(up, across)
        a, b = swept @ across, swept @ along
        b_mid = 0.5 * (float(b.min()) + float(b.max()))
        slab = np.abs(b - b_mid) < PAD_HALF_WIDTH + SLAB_ROOM
        if not slab.any():
            continue
        lo, hi = float(a[slab].min()), float(a[slab].max())
        width = hi - lo
        gap = width + OPENING
        if width < MIN_WIDTH or gap > GRIPPER_GAP_RANGE[1]:
            continue
        middle = 0.5 * (lo + hi) * across + b_mid * along
        # The point on the plane under the middle, then up to the tool point.
        ground = middle - float(middle @ up + plane.offset) * up
        at = ground + (tip + TIP_TO_TOOL) * up
        found.append((width, across, along if float(along @ away) >= 0 else -along, at, width, gap))
    found.sort(key=lambda f: f[0])
    grasps: list[tuple[int, float, TopGrasp]] = []
    for rank, (_, across, lean, at, width, gap) in enumerate(found):
        for tilt in TILTS:
            approach = -math.cos(tilt) * up + math.sin(tilt) * lean
            for closing in (across, -across):
                grasps.append(
                    (rank // SLABS_PER_ROUND, tilt, TopGrasp(_frame(approach, closing, at), width, gap))
                )
    grasps.sort(key=lambda g: (g[0], g[1]))
    return [g for _, _, g in grasps]
