"""The placer's world model: what the robot sees around the surface, and its planning world.

The found surface as a slab, fresh self-filtered depth views of the surface's surroundings as
voxel obstacles (minus the held object's points) and the object model attached to the gripper
(or, once released, standing where it was set down).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.geometry.hull import clip_polygon, distance_to_outline, points_in_polygon
from placebench.geometry.pose import Pose
from placebench.motion.planning_world import PlanningWorld, voxel_obstacles
from placebench.perception.object_model import ObjectModel
from placebench.perception.self_filter import RobotSelfModel, self_filter_mask
from placebench.perception.surface import Surface
from placebench.perception.views import robot_free_points, without_held
from placebench.robot.names import ArmNames, Side

if TYPE_CHECKING:
    from placebench.robot.interface import RobotInterface


def sensed_view(
    robot: RobotInterface,
    side: Side,
    surface: Surface,
    model: ObjectModel,
    self_model: RobotSelfModel,
    views: int,
    object_margin: float,
) -> NDArray[np.float64]:
    """Fresh self-filtered views of the surface from where the robot stands, minus the held object.

    Args:
        robot: The robot.
        side: The gripper holding the object.
        surface: The surface (its survey points are where the head looks).
        model: The modelled held object (tool frame).
        self_model: The robot's self-filter.
        views: How many of the surface's survey points to look at.
        object_margin: Points this close to the modelled object are its own, metres.

    Returns:
        Points, shape (N, 3), world frame.
    """
    found = []
    for target in surface.survey_points()[:views]:
        robot.head.look_at(target)
        found.append(robot_free_points(robot, self_model))
    return without_held(np.vstack(found), robot.arm(side).tool_pose(), model, object_margin)


#: How far beyond the surface's outline (x, y) and above its plane the obstacles are fine, metres.
NEAR_SURFACE_REACH = 0.1
NEAR_SURFACE_HEIGHT = 0.35


def near_surface(points: NDArray[np.float64], surface: Surface) -> NDArray[np.bool_]:
    """Which points stand on or just around the surface, shape (N,).

    Within :data:`NEAR_SURFACE_REACH` of the outline's bounding box and from that far below the
    plane to :data:`NEAR_SURFACE_HEIGHT` above it: the clutter between which the object goes down.
    """
    return _around(points, surface, NEAR_SURFACE_HEIGHT)[0]


def _around(
    points: NDArray[np.float64], surface: Surface, up_to: float
) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """Which points lie around the surface, and every point's height over its plane, shapes (N,).

    Within :data:`NEAR_SURFACE_REACH` of the outline's bounding box (x, y), from that far below the
    plane to ``up_to`` above it, metres.
    """
    if len(points) == 0:
        return np.zeros(0, dtype=bool), np.zeros(0)
    lo = surface.polygon.min(axis=0) - NEAR_SURFACE_REACH
    hi = surface.polygon.max(axis=0) + NEAR_SURFACE_REACH
    height = surface.plane.distances(points)
    inside = np.all((points[:, :2] >= lo) & (points[:, :2] <= hi), axis=1)
    return np.asarray(inside & (height > -NEAR_SURFACE_REACH) & (height < up_to)), height


#: Seen points over a surface, within its outline, from this high above its plane to
#: :data:`ROOF_REACH` belong to a board over it (a shelf's or a cabinet's), metres.
ROOF_CLEARANCE = NEAR_SURFACE_HEIGHT
ROOF_REACH = 1.0
#: Fewest such points that show a board.
ROOF_POINTS = 50
#: How far below its lowest seen face a board over the surface is taken to reach, metres (the
#: scenes' boards are 2 cm thick).
ROOF_THICKNESS = 0.03
#: Room a board over the surface is cut back to from what the robot holds in its slab, metres.
ROOF_ROBOT_ROOM = 0.01


def roof(
    points: NDArray[np.float64], surface: Surface, occupied: NDArray[np.float64] | None = None
) -> trimesh.Trimesh | None:
    """The board over the surface, if the robot sees one, as a slab over the whole outline.

    Looking down into a shelf's compartment, the head sees the far part of the board above it;
    the near part, under which the arm reaches in, is out of view, and the arm struck it. The
    boards of a shelf or a cabinet span the same outline: the slab spans the surface's outline,
    from the lowest seen face over it (the 5th percentile of the points' heights) down
    :data:`ROOF_THICKNESS`. The found outline can reach a few centimetres past the board above
    it, and a board cannot stand where the robot holds its object now: where the ``occupied``
    solid reaches the slab's height, it is cut back, square to the way from the outline's centre
    to it, to :data:`ROOF_ROBOT_ROOM` short of its nearest vertex (``full`` 66: a bottle carried just before a
    shelf's upper board was 4 cm deep in a slab over the whole outline, and no plan could start).

    Args:
        points: Seen points, world frame, shape (N, 3).
        surface: The surface.
        occupied: The vertices of a solid the robot occupies now (the held object's hull),
            world frame, shape (K, 3); None: none.

    Returns:
        The slab (convex), or None where fewer than :data:`ROOF_POINTS` points are over it, or
        nothing of it is left.
    """
    if len(points) < ROOF_POINTS:
        return None
    height = surface.plane.distances(points)
    over = (height > ROOF_CLEARANCE) & (height < ROOF_REACH)
    if np.count_nonzero(over) < ROOF_POINTS:
        return None
    inside = points_in_polygon(points[over, :2], surface.polygon)
    if np.count_nonzero(inside) < ROOF_POINTS:
        return None
    face = surface.height + float(np.percentile(height[over][inside], 5))
    outline = surface.polygon
    if occupied is not None and len(occupied):
        outline = _short_of(outline, occupied, face)
        if len(outline) < 3:
            return None
    top = np.column_stack([outline, np.full(len(outline), face)])
    return trimesh.Trimesh(np.vstack([top, top - np.array([0.0, 0.0, ROOF_THICKNESS])])).convex_hull


def _short_of(
    outline: NDArray[np.float64], occupied: NDArray[np.float64], face: float
) -> NDArray[np.float64]:
    """The board's outline cut back short of the ``occupied`` solid where it reaches the slab (:func:`roof`).

    The solid's vertices may all lie above and below the slab: its height range is what counts.
    """
    z = occupied[:, 2]
    if z.max() <= face - ROOF_THICKNESS - ROOF_ROBOT_ROOM or z.min() >= face + ROOF_ROBOT_ROOM:
        return outline
    xy = occupied[:, :2]
    way = xy.mean(axis=0) - outline.mean(axis=0)
    norm = float(np.linalg.norm(way))
    if norm < 1e-9:
        return outline
    way /= norm
    cut = float(np.min(xy @ way)) - ROOF_ROBOT_ROOM
    if cut >= float(np.max(outline @ way)):
        return outline
    return clip_polygon(outline, way, cut)


#: Points the search saw within this of the surface's plane are its top, whatever their height
#: (seen from 2-3 m, a top's points spread about 1 cm across it), metres.
REMEMBERED_BAND = 0.05
#: Points the search saw over the surface's top, this far inside its outline or more, are left to
#: the fresh views (the clutter and the site), metres.
REMEMBERED_EDGE = 0.03


def remembered(seen: NDArray[np.float64], surface: Surface) -> NDArray[np.float64]:
    """What the search saw around the surface that the views from beside it cannot see.

    From beside the surface the head sees nothing nearer than the Kinect's 0.8 m and little above
    the top: the upper part of a shelf's side panel, by the shoulder, is out of every view, and
    the forearm and the fingers struck it on the way in and back (`surfaces` 125 and 168, `full`
    133 and 171). The search saw the shelf whole from afar. Its points stand for what is around
    the surface (within :data:`NEAR_SURFACE_REACH` of the outline's bounding box, from that far
    below the plane to :data:`ROOF_REACH` above it), except the top itself (within
    :data:`REMEMBERED_BAND` of the plane) and what stands on it (over the outline, more than
    :data:`REMEMBERED_EDGE` inside, up to :data:`ROOF_CLEARANCE`): the fresh views see those
    better, and they decide where the object goes.

    Args:
        seen: Every point the robot has seen of the room, world frame, shape (N, 3).
        surface: The surface.

    Returns:
        The points kept, shape (M, 3).
    """
    if len(seen) == 0:
        return seen
    around, height = _around(seen, surface, ROOF_REACH)
    pts, height = seen[around], height[around]
    off_top = np.abs(height) > REMEMBERED_BAND
    pts, height = pts[off_top], height[off_top]
    over = points_in_polygon(pts[:, :2], surface.polygon) & (height < ROOF_CLEARANCE)
    inner = over.copy()
    inner[over] = distance_to_outline(pts[over, :2], surface.polygon) > REMEMBERED_EDGE
    return pts[~inner]


#: The search's points within this of the robot's body or the held object as they are now are
#: dropped, metres: the robot stands there. Seen from 2-3 m a point lies up to a depth step
#: (2.6 cm at 3 m) off, and its 3 cm voxel reaches 2.6 cm further: in ``full`` 66 such points
#: of a shelf's upper board put the carried bottle, at its carrying joints, 2.9 cm deep in their
#: voxels, and no plan could start.
REMEMBERED_ROBOT_ROOM = 0.05


def unoccupied(
    points: NDArray[np.float64],
    robot: RobotInterface,
    self_model: RobotSelfModel,
    held: tuple[Pose, ObjectModel] | None = None,
) -> NDArray[np.float64]:
    """``points`` less those within :data:`REMEMBERED_ROBOT_ROOM` of the robot or what it holds now.

    Args:
        points: Points seen from afar (:func:`remembered`), world frame, shape (N, 3).
        robot: The robot (its joint states now).
        self_model: The robot's self-filter (updated here).
        held: The holding gripper's tool pose and the held object's model (None: nothing held).

    Returns:
        The points kept, shape (M, 3).
    """
    if len(points) == 0:
        return points
    self_model.update(robot.joint_states())
    kept = points[self_filter_mask(self_model, points, REMEMBERED_ROBOT_ROOM)]
    return kept if held is None else without_held(kept, held[0], held[1], REMEMBERED_ROBOT_ROOM)


def planning_world(
    robot: RobotInterface,
    side: Side,
    surface: Surface,
    obstacles: NDArray[np.float64],
    attached: ObjectModel | None,
    voxel: float,
    placed: Pose | None = None,
    pad: float = 0.0,
    fine_voxel: float | None = None,
    gap: float | None = None,
    board: trimesh.Trimesh | None = None,
    clearance: float = 0.0,
) -> PlanningWorld:
    """The planning world: surface slab, voxel obstacles, attached (or placed) object.

    Args:
        robot: The robot (its joint states).
        side: The planning arm.
        surface: The surface (a slab).
        obstacles: Obstacle points, world frame, shape (N, 3).
        attached: The held object's model, attached to the gripper (None: nothing held).
        voxel: Voxel size of the obstacles, metres.
        placed: Where the object now stands (its tool pose at release): the model becomes a
            fixed obstacle there instead of attached.
        pad: Grows every voxel by this much on each side (the surface slab keeps its size), for
            moves that should keep clear of what was seen, metres.
        fine_voxel: Voxel size of the points :func:`near_surface` (where the object goes down
            between the clutter), metres (None: ``voxel`` everywhere).
        gap: The planning arm's finger gap in this world, metres (None: as the joint states
            say); the fingers opened to let go are checked with the gap they open to.
        board: The board over the surface (:func:`roof`), an obstacle too (None: none).
        clearance: Room the arm and what it holds must keep from every obstacle, the surface
            slab and the board included (:class:`~placebench.motion.planning_world.PlanningWorld`),
            metres.
    """
    if fine_voxel is None:
        voxels = voxel_obstacles(obstacles, voxel)
    else:
        near = near_surface(obstacles, surface)
        voxels = voxel_obstacles(obstacles[~near], voxel) + voxel_obstacles(obstacles[near], fine_voxel)
    boxes = [replace(b, half_extents=b.half_extents + pad) for b in voxels]
    meshes = [surface.collision_mesh()]
    if board is not None:
        meshes.append(board)
    if placed is not None and attached is not None:
        verts = placed.transform_points(np.asarray(attached.collision_mesh.vertices))
        meshes.append(trimesh.Trimesh(verts).convex_hull)
        attached = None
    mesh_attached = attached.collision_mesh if attached is not None else None
    states = robot.joint_states()
    if gap is not None:
        fingers = ArmNames.of(side).finger_joints
        finger = np.isin(np.asarray(states.names), fingers)
        states = replace(states, positions=np.where(finger, gap / len(fingers), states.positions))
    return PlanningWorld(states, side, boxes, meshes, mesh_attached, clearance)
