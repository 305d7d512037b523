"""Filtering what the head Kinect sees: one set of rules for stages 3, 4 and 5.

Every view a stage takes of its surroundings goes through :func:`robot_free_points` (the robot's
own body removed by the self-filter); then, by what the stage needs, :func:`without_hands` (what
the grippers hold is the robot's, not an obstacle or a surface), :func:`without_held` (the points
of the modelled held object), :func:`obstacle_points` (neither the floor nor the surface's own
top) and :func:`base_obstacles` (what the base must drive around).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.point_cloud import voxel_downsample
from placebench.geometry.point_select import beyond
from placebench.geometry.pose import Pose
from placebench.geometry.ransac import Plane
from placebench.perception.free_space import STANDING_BAND
from placebench.perception.self_filter import RobotSelfModel, self_filter_mask
from placebench.robot.kinect import DepthMode
from placebench.robot.names import Side

if TYPE_CHECKING:
    from placebench.perception.object_model import ObjectModel
    from placebench.robot.interface import RobotInterface

#: Points this close to a gripper's tool frame belong to what it holds, metres.
HAND_RADIUS = 0.25
#: Points below this height are the floor, metres.
FLOOR_HEIGHT = 0.05
#: Points above this height are out of the base's way, metres.
BASE_CEILING = 2.0


def robot_free_points(robot: RobotInterface, self_model: RobotSelfModel) -> NDArray[np.float64]:
    """One head view (world frame, shape (N, 3)) with the robot's own body filtered out."""
    frame = robot.capture(DepthMode.NORMAL)
    pts, _ = frame.world_points()
    self_model.update(robot.joint_states())
    return pts[self_filter_mask(self_model, pts)]


def without_hands(robot: RobotInterface, pts: NDArray[np.float64]) -> NDArray[np.float64]:
    """``pts`` without what lies within :data:`HAND_RADIUS` of either gripper's tool frame."""
    for side in Side:
        tool = robot.arm(side).tool_pose().position
        pts = pts[beyond(pts, tool, HAND_RADIUS)]
    return pts


def capture_cloud(robot: RobotInterface, self_model: RobotSelfModel, voxel: float) -> NDArray[np.float64]:
    """One head view in the world frame: self-filtered, without what the hands hold, downsampled."""
    pts = without_hands(robot, robot_free_points(robot, self_model))
    return voxel_downsample(pts, voxel) if len(pts) else pts


def without_held(
    pts: NDArray[np.float64], tool: Pose, model: ObjectModel, margin: float
) -> NDArray[np.float64]:
    """``pts`` without those within ``margin`` of the modelled held object at tool pose ``tool``."""
    if len(pts) == 0:
        return pts
    hull = model.hull
    local = tool.inverse().transform_points(pts)
    # Only points within the bounding sphere of the hull grown by ``margin`` can be inside.
    centre, radius = _grown_hull_sphere(hull.vertices, hull.normals, hull.offsets, margin)
    near = np.flatnonzero(np.sum((local - centre) ** 2, axis=1) <= radius * radius)
    inside = np.zeros(len(pts), dtype=bool)
    if len(near):
        inside[near] = np.max(local[near] @ hull.normals.T + hull.offsets, axis=1) < margin
    return pts[~inside]


def _grown_hull_sphere(
    vertices: NDArray[np.float64], normals: NDArray[np.float64], offsets: NDArray[np.float64], margin: float
) -> tuple[NDArray[np.float64], float]:
    """A sphere holding ``{x : max(normals @ x + offsets) < margin}`` (the hull, planes pushed out).

    Its corners are where the pushed-out planes meet (further out than ``margin`` at sharp ones),
    so the radius comes from their intersection, not from the hull's own vertices.
    """
    centre = vertices.mean(axis=0)
    if margin <= 0:
        return centre, float(np.max(np.linalg.norm(vertices - centre, axis=1)))
    from scipy.spatial import HalfspaceIntersection

    try:
        corners = HalfspaceIntersection(
            np.hstack([normals, (offsets - margin)[:, None]]), centre
        ).intersections
        return centre, float(np.max(np.linalg.norm(corners - centre, axis=1))) * (1 + 1e-9) + 1e-9
    except Exception:  # a degenerate hull (QhullError, ...): every point is tested
        return centre, float("inf")


def obstacle_points(view: NDArray[np.float64], plane: Plane) -> NDArray[np.float64]:
    """The points of ``view`` that are obstacles: neither the floor nor the surface itself.

    A point counts as standing on (or below) the surface from the free-space map's standing band
    on (:data:`~placebench.perception.free_space.STANDING_BAND`, 1.5 cm from the plane).
    """
    if len(view) == 0:
        return view
    height = plane.distances(view)
    return view[(view[:, 2] > FLOOR_HEIGHT) & (np.abs(height) > STANDING_BAND[0])]


def base_obstacles(seen: NDArray[np.float64]) -> NDArray[np.float64]:
    """The base planner's obstacles: the (x, y) of everything seen above the floor, shape (K, 2).

    The target surface's own top is among them; its points are within the stand-off anyway.
    """
    if len(seen) == 0:
        return np.zeros((0, 2))
    return seen[(seen[:, 2] > FLOOR_HEIGHT) & (seen[:, 2] < BASE_CEILING)][:, :2]
