"""Whether a scanning move would swing the held object into the robot's own body.

A scan turns the held object about the wrist; a large object (a cereal box held by one end) can
meet the holding arm's forearm on the way, which pushes it through the fingers and drops it later
in the trial. Before each view the robot checks the move against what it has seen of the object
so far: the points of the partial model (tool frame) are carried along the move's joint-space line
by the robot's own kinematics, and the move is refused if any comes closer than a margin to the
robot's collision geometry (the holding gripper's palm and fingers excepted: they touch the object
by design). Only the robot's own model and joint states are used.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.geometry.point_cloud import voxel_groups
from placebench.geometry.pose import Pose
from placebench.perception.self_filter import SIGNED_DISTANCE_REACH, RobotSelfModel
from placebench.robot.names import ArmNames, Side

#: Largest joint step between two checked configurations of a move, radians.
CLEARANCE_STEP = 0.05
#: Edge of the cells the points are grouped by when a move is checked against a limit, metres.
CLUSTER_PITCH = 0.02


def _clusters(
    pts: NDArray[np.float64], pitch: float
) -> tuple[NDArray[np.int_], NDArray[np.float64], NDArray[np.float64]]:
    """The points grouped by cells of ``pitch``.

    Returns:
        Each point's group, shape (N,); each group's centroid, shape (G, 3), and radius (its
        farthest point from the centroid), shape (G,), metres.
    """
    group, count, centers = voxel_groups(pts, pitch)
    radii = np.zeros(len(count))
    np.maximum.at(radii, group, np.linalg.norm(pts - centers[group], axis=1))
    return group, centers, radii


def geoms_but_gripper(robot: RobotSelfModel, side: Side) -> NDArray[np.int_]:
    """The robot's collision geoms other than ``side``'s palm and fingers."""
    names = ArmNames.of(side)
    m = robot.model
    gripper = {m.body(b).id for b in (names.palm_body, *names.finger_bodies)}
    return np.array([g for g in robot.geoms if int(m.geom_bodyid[g]) not in gripper], dtype=int)


def move_clearance(
    robot: RobotSelfModel,
    side: Side,
    start: ArrayLike,
    goal: ArrayLike,
    points_in_tool: ArrayLike,
    step: float = CLEARANCE_STEP,
    limit: float = float("inf"),
) -> float:
    """The smallest distance of the held points to the robot along a straight joint-space move.

    Args:
        robot: The robot's self model, updated with its current joint states (every joint but
            the arm's is taken from there).
        side: The arm that moves and holds the object.
        start: Arm joint positions at the move's start, shape (7,), rad.
        goal: Arm joint positions at its end, shape (7,), rad.
        points_in_tool: What is known of the held object, tool frame, shape (N, 3), metres.
        step: Largest joint step between checked configurations, rad.
        limit: Distances of ``limit`` or more need not be resolved, metres: a result below it
            is the smallest distance (to within rounding in the last bit), and a result of
            ``limit`` or more only says that no point comes closer than ``limit``. With a
            finite limit the points are grouped in cells of :data:`CLUSTER_PITCH`, and a group
            is measured point by point only where its centroid's distance less its radius (a
            lower bound: a distance changes by at most the distance moved) is under the limit,
            so the answer to ``< limit`` is that of every point measured.

    Returns:
        The distance, metres (negative inside the robot; inf without points). The arm's joints
        of the self model are restored afterwards.
    """
    pts = np.asarray(points_in_tool, dtype=float).reshape(-1, 3)
    if len(pts) == 0:
        return float("inf")
    names = ArmNames.of(side)
    qa, qb = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    n = max(1, int(np.ceil(np.max(np.abs(qb - qa)) / step)))
    geoms = geoms_but_gripper(robot, side)
    reach = robot.model.geom_rbound[geoms] + SIGNED_DISTANCE_REACH
    # The points' bounding sphere (tool frame): a geom farther from it than its own reach
    # measures nothing (signed_distance gives inf there), so it is left out, which is exact.
    center = (pts.min(axis=0) + pts.max(axis=0)) / 2.0
    radius = float(np.sqrt(np.max(np.sum((pts - center) ** 2, axis=1))))
    groups = _clusters(pts, CLUSTER_PITCH) if np.isfinite(limit) else None
    kept = robot.arm_positions(names.joints)
    closest = float("inf")
    try:
        for i in range(n + 1):
            robot.set_arm(names.joints, qa + (qb - qa) * (i / n))
            tool = Pose.from_matrix(*robot.site_frame(names.tool_frame))
            away = np.linalg.norm(robot.geom_positions(geoms) - tool.transform_points(center[None]), axis=1)
            near = geoms[away < radius + reach]
            if not near.size:
                continue
            if groups is None:
                closest = min(closest, float(robot.signed_distance(tool.transform_points(pts), near).min()))
                continue
            group, centers, radii = groups
            # A centroid beyond every geom's reach is at least SIGNED_DISTANCE_REACH away.
            bound = robot.signed_distance(tool.transform_points(centers), near)
            close = np.minimum(bound, SIGNED_DISTANCE_REACH) - radii < min(limit, closest)
            if close.any():
                world = tool.transform_points(pts[close[group]])
                closest = min(closest, float(robot.signed_distance(world, near).min()))
    finally:
        robot.set_arm(names.joints, kept)
    return closest
