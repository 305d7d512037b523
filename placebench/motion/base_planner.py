"""Planar paths for the base that keep clear of the obstacles the robot has seen (GoToPose).

The seen obstacle points are projected onto a 2-D occupancy grid (5 cm), inflated by the robot's
radius, and A* finds the shortest 8-connected path; the path is then pruned to the waypoints
where a straight drive would hit something. The last waypoint carries the goal heading.
"""

from __future__ import annotations

import heapq
import logging
import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

from placebench.exceptions import PlacebenchError
from placebench.geometry.pose import PlanarPose
from placebench.motion.base_sweep import leg_poses, sweep_clear
from placebench.motion.carried_sweep import CarriedCheck
from placebench.robot.base import Base
from placebench.robot.stage_views import BaseView

logger = logging.getLogger(__name__)

#: Radius of the PR2's footprint with its arms folded, metres.
ROBOT_RADIUS = 0.45
#: Headings (evenly spaced, the present one among them) at which a leg that sweeps what was seen
#: may be driven instead (:func:`drive_along`).
LEG_HEADINGS = 12
#: Room the base's square keeps from every seen point at a goal, at the goal's heading, metres
#: (the driver's tolerance on a base goal): a goal 0.40 m from a drum had its corner in the drum.
GOAL_MARGIN = 0.01


class BasePathError(PlacebenchError):
    """No collision-free base path exists in the seen map."""


class SweepsSeenError(BasePathError):
    """Every way to drive a leg of the path sweeps the base or the carried object through what was seen."""


def plan_base_path(
    start: PlanarPose,
    goal: PlanarPose,
    obstacles_xy: ArrayLike,
    robot_radius: float = ROBOT_RADIUS,
    resolution: float = 0.05,
    margin: float = 1.5,
) -> list[PlanarPose]:
    """Waypoints from ``start`` to ``goal`` avoiding obstacle points.

    Args:
        start: Current base pose.
        goal: Goal pose.
        obstacles_xy: Seen obstacle points (world x, y), shape (N, 2), metres.
        robot_radius: Clearance kept from every obstacle point, metres.
        resolution: Grid cell size, metres.
        margin: Extra map extent around start and goal, metres.

    Raises:
        BasePathError: If the goal is blocked (within ``robot_radius`` of a point, or the base's
            square at the goal's heading within :data:`GOAL_MARGIN` of one) or unreachable.
    """
    pts = np.asarray(obstacles_xy, dtype=float).reshape(-1, 2)
    lo = np.minimum([start.x, start.y], [goal.x, goal.y]) - margin
    hi = np.maximum([start.x, start.y], [goal.x, goal.y]) + margin
    shape = np.ceil((hi - lo) / resolution).astype(int) + 1
    occ = np.zeros(shape, dtype=bool)
    tree = cKDTree(pts) if len(pts) else None
    if tree is not None:
        # A cell is blocked when its centre is within the robot's radius of a point (exactly, so a
        # goal at the radius is not lost to grid rounding).
        ij = np.indices(tuple(int(n) for n in shape)).reshape(2, -1).T
        dist, _ = tree.query(lo + ij * resolution, distance_upper_bound=robot_radius)
        occ = np.isfinite(dist).reshape(shape)

    def cell(x: float, y: float) -> tuple[int, int]:
        return round((x - lo[0]) / resolution), round((y - lo[1]) / resolution)

    s, g = cell(start.x, start.y), cell(goal.x, goal.y)
    if tree is not None and float(tree.query([goal.x, goal.y])[0]) < robot_radius:
        raise BasePathError(
            f"the base goal ({goal.x:.2f}, {goal.y:.2f}) is within {robot_radius} m of an obstacle"
        )
    if tree is not None and not sweep_clear(np.array([[goal.x, goal.y, goal.yaw]]), tree, margin=GOAL_MARGIN):
        raise BasePathError(
            f"the base's square at its goal ({goal.x:.2f}, {goal.y:.2f}, {math.degrees(goal.yaw):.0f} deg) "
            f"comes within {GOAL_MARGIN} m of an obstacle"
        )
    occ[g] = False  # the goal itself is free (its cell centre may be a little closer)
    occ[s] = False  # the robot is where it is
    moves = [(dx, dy, math.hypot(dx, dy)) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if dx or dy]
    dist = {s: 0.0}
    parent: dict[tuple[int, int], tuple[int, int]] = {}
    heap = [(math.dist(s, g), s)]
    while heap:
        _, c = heapq.heappop(heap)
        if c == g:
            break
        for dx, dy, w in moves:
            n = (c[0] + dx, c[1] + dy)
            if not (0 <= n[0] < shape[0] and 0 <= n[1] < shape[1]) or occ[n]:
                continue
            nd = dist[c] + w
            if nd < dist.get(n, math.inf):
                dist[n] = nd
                parent[n] = c
                heapq.heappush(heap, (nd + math.dist(n, g), n))
    else:
        raise BasePathError(f"no collision-free base path to ({goal.x:.2f}, {goal.y:.2f})")
    cells = [g]
    while cells[-1] != s:
        cells.append(parent[cells[-1]])
    cells.reverse()

    def free_line(a: tuple[int, int], b: tuple[int, int]) -> bool:
        n = max(abs(b[0] - a[0]), abs(b[1] - a[1]), 1)
        return not any(
            occ[round(a[0] + (b[0] - a[0]) * t / n), round(a[1] + (b[1] - a[1]) * t / n)]
            for t in range(n + 1)
        )

    keep = [cells[0]]
    i = 0
    while i < len(cells) - 1:
        j = len(cells) - 1
        while j > i + 1 and not free_line(cells[i], cells[j]):
            j -= 1
        keep.append(cells[j])
        i = j
    out = []
    for k, (cx, cy) in enumerate(keep[1:], start=1):
        x, y = lo[0] + cx * resolution, lo[1] + cy * resolution
        if k == len(keep) - 1:
            out.append(goal)
        else:
            px, py = (start.x, start.y) if k == 1 else (out[-1].x, out[-1].y)
            out.append(PlanarPose(float(x), float(y), math.atan2(y - py, x - px)))
    return out or [goal]


def drive_along(
    base: Base | BaseView,
    path: list[PlanarPose],
    seen: ArrayLike | None = None,
    carried: CarriedCheck | None = None,
) -> bool:
    """Drives the base through the waypoints; returns whether the last was reached.

    Args:
        base: The base.
        path: The waypoints.
        seen: The seen obstacle points (x, y), shape (K, 2): where given, a leg whose turn would
            swing the base's square into them (:func:`~placebench.motion.base_sweep.sweep_clear`)
            is driven as a turn on the spot and then the drive, or the drive and then the turn,
            whichever is clear (as planned where neither is).
        carried: Where given, a leg must also keep the carried object clear of what was seen
            (:class:`~placebench.motion.carried_sweep.CarriedCheck`), likewise.
    """
    tree = _seen_tree(seen)
    result = None
    for waypoint in path:
        checked = tree is not None or carried is not None
        legs = _clear_legs(base.pose(), waypoint, tree, carried) if checked else [waypoint]
        if legs is None:
            logger.debug(
                "every way to (%.2f, %.2f) sweeps what was seen: driven as planned", waypoint.x, waypoint.y
            )
            legs = [waypoint]
        for leg in legs:
            result = base.go_to(leg)
            if not result.reached:
                return False
    return result is None or result.reached


def _seen_tree(seen: ArrayLike | None) -> cKDTree | None:
    """A k-d tree of the seen points (x, y) (None: none seen)."""
    pts = np.asarray(seen, dtype=float).reshape(-1, 2) if seen is not None else np.zeros((0, 2))
    return cKDTree(pts) if len(pts) else None


def _clear(poses: np.ndarray, tree: cKDTree | None, carried: CarriedCheck | None) -> bool:
    """Whether the base's square and the carried object miss what was seen at every pose."""
    if tree is not None and not sweep_clear(poses, tree):
        return False
    return carried is None or carried.clear(poses)


def sweeping_legs(
    start: PlanarPose, path: list[PlanarPose], seen: ArrayLike, carried: CarriedCheck | None = None
) -> int:
    """How many legs of ``path`` from ``start`` no way of driving keeps clear (:func:`drive_along`).

    Each leg starts where the one before it ends; nothing moves.
    """
    tree = _seen_tree(seen)
    if tree is None and carried is None:
        return 0
    count, here = 0, start
    for waypoint in path:
        count += _clear_legs(here, waypoint, tree, carried) is None
        here = waypoint
    return count


def _clear_legs(
    here: PlanarPose, goal: PlanarPose, tree: cKDTree | None, carried: CarriedCheck | None = None
) -> list[PlanarPose] | None:
    """The goals to drive through: ``[goal]`` if clear, else turning first or last, if clear.

    Where neither is, the base (which drives sideways as well as ahead) turns on the spot to one of
    :data:`LEG_HEADINGS` headings, drives there at it and turns to the goal's heading at the end:
    the first of these that is clear, nearest the present heading first. None where none is.
    """
    if _clear(leg_poses(here, goal), tree, carried):
        return [goal]
    for via in (PlanarPose(here.x, here.y, goal.yaw), PlanarPose(goal.x, goal.y, here.yaw)):
        if _clear(np.vstack([leg_poses(here, via), leg_poses(via, goal)]), tree, carried):
            logger.debug(
                "the base turns at (%.2f, %.2f): its corners or the carried object would sweep what was seen",
                via.x,
                via.y,
            )
            return [via, goal]
    turns = sorted(range(1, LEG_HEADINGS), key=lambda k: min(k, LEG_HEADINGS - k))
    for k in turns:
        yaw = here.yaw + 2.0 * math.pi * k / LEG_HEADINGS
        legs = [PlanarPose(here.x, here.y, yaw), PlanarPose(goal.x, goal.y, yaw), goal]
        poses = np.vstack([leg_poses(a, b) for a, b in zip([here, *legs[:-1]], legs, strict=True)])
        if _clear(poses, tree, carried):
            logger.debug(
                "the base drives to (%.2f, %.2f) at %.0f deg: every other way sweeps what was seen",
                goal.x,
                goal.y,
                math.degrees(yaw),
            )
            return legs
    return None
