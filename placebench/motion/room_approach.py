"""Approach ``room``: drive to the side of the surface where the object fits.

Beyond the thesis, whose approach (``closest-point``) drives to the surface point nearest the
robot: on a crowded table the strip in reach from there may have no room at all while the far
side has plenty. ``room`` first drives to the ``closest-point`` goal and looks over the surface
from there (:data:`LOOKS` views: from afar, what stands on a crowded table hides much of its top),
updating the free-space map; the updated surface goes on to the place stage. If the object's
footprint (in its chosen stable pose, grown for the fingers) fits somewhere within :data:`ROOM_REACH`
of the holding arm's shoulder, it stays: on a clear table it is the thesis's approach. Otherwise
it finds the cells where the footprint fits at one of 10 roll angles, as ``site=clearance`` does,
keeps those within :data:`ROOM_MAX_DEPTH` of the surface's outline (the arm reaches no deeper), and
ranks them by clearance (up to :data:`~placebench.perception.free_space.CLEAR_ENOUGH`), then by depth
(in 10 cm bands), then by how short the drive is. The base goal for a cell is at the stand-off
outside the nearest edge of the outline, facing that edge squarely, shifted along it so that the
holding arm's shoulder is in line with the cell; the first goal the base planner finds a path to
is driven to. Where the chosen pose's footprint fits nowhere within reach of an edge, the same is
done, in rank order, for the footprints of the next-ranked poses the placer may fall back on
(:attr:`StageContext.alternatives <placebench.perception.context.StageContext.alternatives>`):
the first that fits in reach from here keeps the robot here, the first that fits elsewhere
chooses the goals (:func:`room_plan`). Where none fits it stays at the ``closest-point`` goal
and the placer reports the lack of room. Where the ``closest-point`` goal itself has no path (it
stands within the stand-off clearance of other furniture), it drives to a goal beside room seen
so far, else before the middle of another edge of the outline (:func:`edge_goals`), and goes on
from there as from the ``closest-point`` goal. A goal where the carried object would stand in
what was seen (:class:`~placebench.motion.carried_sweep.CarriedCheck`) is passed over for the
next; where every other fails, the first passed over is driven to all the same on the way to a
first stand-off, but not after the look: a base that stands at a goal it reached stays there
rather than drive a way that sweeps what it saw (:meth:`RoomApproach._move_for_room`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.footprint import Footprint, roll_angles
from placebench.geometry.point_cloud import thin_out
from placebench.geometry.pose import PlanarPose
from placebench.motion.approach import (
    SKIP_DISTANCE,
    STANDOFF,
    Approacher,
    ApproachResult,
    already_at,
    approach_goal,
    arrival,
    carried_check,
    drive_in,
    drive_to_stand_off,
    turning_point,
)
from placebench.motion.base_planner import BasePathError, SweepsSeenError
from placebench.motion.carried_sweep import CarriedCheck
from placebench.perception.free_space import clearance_map, clearance_rank, fitting_cells
from placebench.perception.self_filter import RobotSelfModel
from placebench.perception.surface import Surface
from placebench.perception.views import base_obstacles, capture_cloud
from placebench.robot.limits import ROOM_MAX_DEPTH, ROOM_REACH, SHOULDER_OFFSET
from placebench.robot.names import Side

logger = logging.getLogger(__name__)

if TYPE_CHECKING:
    from placebench.perception.context import StageContext
    from placebench.robot.interface import RobotInterface

#: Base goals tried (distinct targets) before giving up.
MAX_GOALS = 6
#: Smallest distance between two tried targets, metres.
TARGET_SPACING = 0.1
#: Smallest distance between two goals before the outline's edges (:func:`edge_goals`), metres.
EDGE_GOAL_SPACING = 0.3
#: Views taken from the closest-point goal when no room is known: the centroid, then the two
#: ends of the outline's longest diagonal seen from there.
LOOKS = 3


def nearest_edge(polygon: NDArray[np.float64], xy: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """For each point, the nearest point of a convex CCW outline's boundary and its outward normal.

    Args:
        polygon: The outline, shape (K, 2).
        xy: Points inside it, shape (N, 2).

    Returns:
        ``(closest, normal, depth)``: shapes (N, 2), (N, 2) and (N,).
    """
    a = polygon
    edge = np.roll(polygon, -1, axis=0) - a
    length2 = np.maximum(np.einsum("kd,kd->k", edge, edge), 1e-12)
    t = np.clip(np.einsum("nkd,kd->nk", xy[:, None, :] - a[None], edge) / length2, 0.0, 1.0)
    foot = a[None] + t[..., None] * edge[None]
    dist = np.linalg.norm(xy[:, None, :] - foot, axis=2)
    k = np.argmin(dist, axis=1)
    rows = np.arange(len(xy))
    normal = np.column_stack([edge[k, 1], -edge[k, 0]]) / np.sqrt(length2[k])[:, None]
    return foot[rows, k], normal, dist[rows, k]


def room_goals(
    surface: Surface, footprint: Footprint, here: PlanarPose, side: Side | None = None
) -> list[PlanarPose]:
    """Base goals from which a place where ``footprint`` fits is in reach, best first.

    Each goal faces the nearest edge of the outline squarely, at the stand-off outside it, shifted
    along the edge so that the shoulder of the arm on ``side`` (None: the base centre) is in line
    with the target. Empty when the footprint fits nowhere within :data:`ROOM_MAX_DEPTH` of the outline.
    """
    fs = surface.free_space
    fits = fitting_cells(fs.free, fs.resolution, footprint, roll_angles()).any(axis=0)
    if not fits.any():
        return []
    ij = np.argwhere(fits)
    xy = fs.origin + (ij + 0.5) * fs.resolution
    closest, normal, depth = nearest_edge(surface.polygon, xy)
    near = depth <= ROOM_MAX_DEPTH
    if not near.any():
        return []
    ij, xy, closest, normal, depth = ij[near], xy[near], closest[near], normal[near], depth[near]
    left = np.column_stack([normal[:, 1], -normal[:, 0]])  # the base's left when facing -normal
    lateral = 0.0 if side is None else (SHOULDER_OFFSET[1] if side is Side.LEFT else -SHOULDER_OFFSET[1])
    along = np.einsum("nd,nd->n", xy - closest, left)[:, None] - lateral
    goals = closest + STANDOFF * normal + along * left
    enough = clearance_rank(clearance_map(fs.free, fs.resolution)[ij[:, 0], ij[:, 1]])
    drive = np.round(np.linalg.norm(goals - np.array([here.x, here.y]), axis=1), 1)
    order = np.lexsort((xy[:, 1], xy[:, 0], drive, np.round(depth, 1), -enough))
    keep = thin_out(xy[order], TARGET_SPACING, MAX_GOALS)
    return [
        PlanarPose(float(goals[k, 0]), float(goals[k, 1]), math.atan2(-normal[k, 1], -normal[k, 0]))
        for k in order[keep]
    ]


def edge_goals(surface: Surface, here: PlanarPose) -> list[PlanarPose]:
    """Stand-off goals squarely before the middle of each edge of the outline, the nearest first.

    At most :data:`MAX_GOALS`, none within :data:`EDGE_GOAL_SPACING` of another; for when the
    ``closest-point`` goal is ruled out and no room is known yet.
    """
    a = surface.polygon
    edge = np.roll(a, -1, axis=0) - a
    length = np.linalg.norm(edge, axis=1)
    a, edge, length = a[length > 1e-6], edge[length > 1e-6], length[length > 1e-6]
    normal = np.column_stack([edge[:, 1], -edge[:, 0]]) / length[:, None]  # outward (CCW outline)
    goals = a + edge / 2 + STANDOFF * normal
    order = np.argsort(np.linalg.norm(goals - np.array([here.x, here.y]), axis=1), kind="stable")
    keep = thin_out(goals[order], EDGE_GOAL_SPACING, MAX_GOALS)
    return [
        PlanarPose(float(goals[k, 0]), float(goals[k, 1]), math.atan2(-normal[k, 1], -normal[k, 0]))
        for k in order[keep]
    ]


def shoulder_xy(goal: PlanarPose, side: Side | None) -> NDArray[np.float64]:
    """World (x, y) of the shoulder of the arm on ``side`` with the base at ``goal`` (None: the base)."""
    if side is None:
        return np.array([goal.x, goal.y])
    x, y = SHOULDER_OFFSET[0], SHOULDER_OFFSET[1] if side is Side.LEFT else -SHOULDER_OFFSET[1]
    c, s = math.cos(goal.yaw), math.sin(goal.yaw)
    return np.array([goal.x + c * x - s * y, goal.y + s * x + c * y])


def room_in_reach(surface: Surface, footprint: Footprint, goal: PlanarPose, side: Side | None) -> bool:
    """Whether the footprint fits within :data:`ROOM_REACH` of the shoulder with the base at ``goal``."""
    fs = surface.free_space
    fits = np.asarray(fitting_cells(fs.free, fs.resolution, footprint, roll_angles()).any(axis=0))
    xy = fs.cell_centers(fits)
    return bool(len(xy)) and bool(np.any(np.linalg.norm(xy - shoulder_xy(goal, side), axis=1) < ROOM_REACH))


def room_plan(
    surface: Surface, footprints: Sequence[Footprint], first: PlanarPose, here: PlanarPose, side: Side | None
) -> list[PlanarPose]:
    """Where to drive from ``first`` for room, the footprints taken in rank order; empty: stay.

    For each footprint, best-ranked first: if it fits within :data:`ROOM_REACH` of the shoulder
    with the base at ``first`` there is nowhere to go (the placer finds it there); if it fits
    elsewhere, its :func:`room_goals`. Empty also where none fits anywhere within reach of an edge.
    """
    for footprint in footprints:
        if room_in_reach(surface, footprint, first, side):
            return []
        goals = room_goals(surface, footprint, here, side)
        if goals:
            return goals
    return []


def first_room_goals(
    surface: Surface, footprints: Sequence[Footprint], here: PlanarPose, side: Side | None
) -> list[PlanarPose]:
    """The :func:`room_goals` of the best-ranked footprint that has any (empty where none has)."""
    for footprint in footprints:
        goals = room_goals(surface, footprint, here, side)
        if goals:
            return goals
    return []


class CarriedInTheWayError(BasePathError):
    """With the base at ``goal``, the carried object would stand in what was seen."""

    def __init__(self, goal: PlanarPose) -> None:
        super().__init__(f"with the base at ({goal.x:.2f}, {goal.y:.2f}) the carried object is in the way")


class RoomApproach(Approacher):
    """Drive to a stand-off from the part of the surface with room (see the module docstring)."""

    name = "room"

    def __init__(self) -> None:
        self._self_model = RobotSelfModel()

    def run(
        self, robot: RobotInterface, surface: Surface, context: StageContext, rng: np.random.Generator
    ) -> ApproachResult:
        """Plans to the best goal with a path, drives (avoiding seen obstacles), looks at the surface.

        The arguments are :meth:`Approacher.run`'s; ``rng`` draws the extra views' sensor noise.

        Raises:
            BasePathError: If neither the closest-point goal nor, where it has no path, any goal
                beside room seen so far or before an edge of the outline has one.
        """
        obstacles = base_obstacles(context.seen)
        here = robot.base.pose()
        side, footprints = context.side, context.footprints
        goal = first = approach_goal(surface, here)
        carried = carried_check(robot, context)
        try:
            if carried is not None and not carried.clear_at(first):
                raise CarriedInTheWayError(first)
            drive_to_stand_off(robot, first, obstacles, carried, refuse_sweeping=True)
        except BasePathError as exc:
            # The thesis's goal is ruled out (beside other furniture, or the carried object in
            # what stands on the surface there): a goal beside room already seen, else before
            # another edge of the outline.
            others = first_room_goals(surface, footprints, here, side) + edge_goals(surface, here)
            refused = [first] if isinstance(exc, (CarriedInTheWayError, SweepsSeenError)) else []
            goal = first = self._drive(robot, others, obstacles, carried, refused)
        # From afar, what stands on a crowded table hides much of its top: look again here.
        updated = self.look_again(robot, surface, rng)
        goals = room_plan(updated, footprints, first, robot.base.pose(), side)
        if goals:
            goal = self._move_for_room(robot, goals, obstacles, carried, first)
        return arrival(robot, goal, robot.base.pose().distance_to(here) < SKIP_DISTANCE, surface, updated)

    def look_again(self, robot: RobotInterface, surface: Surface, rng: np.random.Generator) -> Surface:
        """The surface with its free-space map updated from :data:`LOOKS` views from here."""
        fs = surface.free_space
        for target in surface.survey_points()[:LOOKS]:
            robot.head.look_at(target)
            fs = fs.seen_again(surface.plane, capture_cloud(robot, self._self_model, fs.resolution / 2))
        return replace(surface, free_space=fs)

    def _move_for_room(
        self,
        robot: RobotInterface,
        goals: list[PlanarPose],
        obstacles: NDArray[np.float64],
        carried: CarriedCheck | None,
        here: PlanarPose,
    ) -> PlanarPose:
        """Drives from ``here`` (a stand-off goal reached) to the first room goal with a clear way.

        Where none has one (no path, or every way sweeps what was seen), the base drives back in
        to where it stood and stays: the placer tries from a goal already reached rather than
        the base being driven through what it saw (``full`` 154: a flashlight's base, driven
        all the same to a goal between a drum and a cabinet, struck them and stopped 0.4 m short).

        Returns:
            The goal driven to, or ``here``.
        """
        stood = robot.base.pose()
        back = turning_point(stood)
        robot.base.go_to(back)
        try:
            return self._drive(robot, goals, obstacles, carried, force=False)
        except BasePathError as exc:
            logger.info("no room goal has a clear way (%s): back to where the base stood", exc)
        if already_at(robot.base.pose(), back):
            robot.base.go_to(stood)  # straight back in, the way it came out
        else:
            drive_in(robot, here, obstacles, direct=True, carried=carried)
        return here

    @staticmethod
    def _drive(
        robot: RobotInterface,
        goals: list[PlanarPose],
        obstacles: NDArray[np.float64],
        carried: CarriedCheck | None = None,
        refused: list[PlanarPose] | None = None,
        force: bool = True,
    ) -> PlanarPose:
        """Drives in (:func:`~placebench.motion.approach.drive_in`) to the first of ``goals`` with a path.

        With ``carried``, a goal where the carried object would stand in what was seen is passed
        over, and so is one whose way there has a leg that sweeps the base or the carried object
        through what was seen however it is driven (``full`` 78, 166 and 177 drove such legs into
        a shelf); where every other goal fails too, the first goal passed over (``refused``
        first: goals passed over before) is driven to all the same (the checks' margins are
        cautious, and the approach does not fail for them), unless ``force`` is False.

        Returns:
            The goal driven to.

        Raises:
            BasePathError: If none has a path.
        """
        here = robot.base.pose()
        error = BasePathError("no base goal to try")
        refused = list(refused or [])
        for goal in goals:
            if already_at(here, goal):
                return goal
            if carried is not None and not carried.clear_at(goal):
                logger.debug("base goal (%.2f, %.2f) passed over: the carried object", goal.x, goal.y)
                refused.append(goal)
                continue
            try:
                drive_in(robot, goal, obstacles, carried=carried, refuse_sweeping=True)
            except SweepsSeenError:
                logger.debug(
                    "base goal (%.2f, %.2f) passed over: every way there sweeps what was seen", goal.x, goal.y
                )
                refused.append(goal)
                continue
            except BasePathError as exc:
                error = exc
                continue
            return goal
        if not force:
            raise error if not refused else SweepsSeenError("every way to a goal sweeps what was seen")
        for goal in refused:
            try:
                drive_in(robot, goal, obstacles, direct=goal is refused[0], carried=carried)
            except BasePathError as exc:
                error = exc
                continue
            return goal
        raise error
