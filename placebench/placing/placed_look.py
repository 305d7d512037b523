"""Looking at the object just set down: does it stand as the robot planned?

After the release the head looks at the release point and takes one self-filtered view. The
object's points are the cluster standing on the surface nearest where the model says the
object should be: points over the plane (past the free-space map's standing band), not within
:data:`SEEN_BEFORE` of anything seen before the release, grouped into connected cells of
:data:`CELL`. The robot aligns its model, from the planned release pose, to the cluster
(:func:`align`): an object that tipped over onto another face needs the model tilted far, fits
it badly, stands higher than the model's top, or lies far from where the model should be.
The alignment can settle near the plan on a partial view of a tipped object (``full`` 55, a
rubber duck tipped 52 deg, fitted tilted 12 deg), so the depth image is asked as well where
the model in the planned pose should stand (:func:`seen_through`): a camera that sees past
much of it sees that it is not there. Everything read is the robot's own: its head camera's
image and points, its model and its plan.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage
from scipy.spatial import cKDTree

from placebench.geometry.pose import Pose
from placebench.perception.free_space import STANDING_BAND
from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface
from placebench.robot.kinect import DepthFrame

logger = logging.getLogger(__name__)

#: Cell of the grid the seen points are grouped on, metres.
CELL = 0.01
#: Points this close to a point seen before the release are what stood there then, metres.
SEEN_BEFORE = 0.015
#: How far from where the model should stand the cluster is looked for, metres.
SEARCH_RADIUS = 0.25
#: Fewest points that make a cluster.
MIN_POINTS = 30
#: The cluster's top: this percentile of its points' heights above the plane.
TOP_PERCENTILE = 95.0
#: Iterations of the alignment of the model to the seen points.
ALIGN_ITERATIONS = 20
#: The object does not stand as planned where the model, aligned to the seen points from the
#: planned pose, had its vertical tilted more than this (radians), or where its points stay a
#: median distance over :data:`SHAPE_TOLERANCE` (metres) from the seen ones.
TURN_TOLERANCE = math.radians(20.0)
SHAPE_TOLERANCE = 0.012
#: Nor does one whose seen top stands this much higher than the model's top in the planned pose,
#: metres (a top seen lower says nothing: something hid it, or the object slid down in the
#: fingers).
TOP_RISE = 0.02
#: Nor does one whose seen points lie a median distance over this from the model in the planned
#: pose (before the alignment), metres: it rolled away, and the alignment may fit it turned less.
AWAY_TOLERANCE = 0.05
#: A model point in the planned pose is seen through where the camera saw this much farther at
#: its pixel, metres, and saw nothing within :data:`SEEN_NEAR` of it (metres): an object that
#: slid a little still has its surface near each model point.
SEEN_PAST = 0.02
SEEN_NEAR = 0.015
#: The model's points the camera would see under the plan: those within :data:`SEEN_PAST` of the
#: nearest model point in their block of this many pixels square.
FRONT_BLOCK = 4
#: Nor does one whose model, in the planned pose, the camera sees through at more than this
#: fraction of its points that it would see there: what is not there cannot hide the background,
#: while an occluder in front of it only makes the depth shorter. Chosen on 160 looks of the
#: four suites (README, "Look, and pick a tipped object up again"): over it, 10 of the 13 objects
#: tipped more than 25 deg that the other tests took for standing, and 2 of 137 placed ones.
SEEN_THROUGH_TOLERANCE = 0.25
#: Fewest seen points the alignment is judged on: a small patch fits a model turned any way
#: (``basic`` 132: 67 points of a chips can standing as planned, fitted tilted by 58 deg).
MIN_ALIGNED = 150


@dataclass(frozen=True)
class PlacedLook:
    """What the robot saw of the object it set down.

    Attributes:
        points: The object's seen points, world frame, shape (N, 3) (empty: none found).
        expected_top: The model's top above the plane in the planned pose, metres.
        seen_top: The cluster's top above the plane, metres (NaN: no cluster).
        off_model: Median distance from the seen points to the model aligned to them, metres
            (NaN: no cluster).
        turned: How far the alignment tilted the model's vertical (the surface's normal in the
            planned pose), radians (NaN: no cluster): a turn about the vertical is not counted (a
            can or a box spun about it looks the same, and the alignment may spin it).
        off_plan: Median distance from the seen points to the model in the planned pose, before
            the alignment, metres (NaN: no cluster).
        seen_through: Fraction of the model's points in the planned pose whose pixel the camera
            saw past (:func:`seen_through`; NaN: not measured, no image or no such pixel).
    """

    points: NDArray[np.float64]
    expected_top: float
    seen_top: float
    off_model: float = float("nan")
    turned: float = float("nan")
    off_plan: float = float("nan")
    seen_through: float = float("nan")

    @property
    def found(self) -> bool:
        """Whether a cluster was seen where the object should be."""
        return len(self.points) > 0

    @property
    def as_planned(self) -> bool:
        """Whether the model, aligned to the seen points, stands upright as planned (False: none found).

        A top seen lower than the model's is not judged: a board over a shelf or the clutter in
        front hides the top of an object standing as planned, and an object that slid down in
        the fingers stands lower than planned, upright. A top seen higher is. The alignment is
        judged only on :data:`MIN_ALIGNED` points or more.
        """
        if not self.found or self.off_plan > AWAY_TOLERANCE or self.seen_top - self.expected_top > TOP_RISE:
            return False
        if self.seen_through > SEEN_THROUGH_TOLERANCE:
            return False
        return len(self.points) < MIN_ALIGNED or (
            self.turned <= TURN_TOLERANCE and self.off_model <= SHAPE_TOLERANCE
        )


def object_cluster(
    view: NDArray[np.float64], surface: Surface, near: NDArray[np.float64], before: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The seen points of the object standing on ``surface`` nearest ``near``.

    Args:
        view: Self-filtered head points, world frame, shape (N, 3).
        surface: The surface the object was set down on.
        near: Where the object should stand, world frame, shape (3,).
        before: Points seen there before the release, world frame, shape (M, 3).

    Returns:
        The cluster's points, shape (K, 3) (empty: none of at least :data:`MIN_POINTS`).
    """
    empty = np.zeros((0, 3))
    if len(view) == 0:
        return empty
    height = surface.plane.distances(view)
    lo, hi = STANDING_BAND
    keep = (height > lo) & (height < hi) & (np.linalg.norm(view[:, :2] - near[:2], axis=1) < SEARCH_RADIUS)
    pts = view[keep]
    if len(before) and len(pts):
        distance, _ = cKDTree(before).query(pts, distance_upper_bound=SEEN_BEFORE)
        pts = pts[~np.isfinite(distance)]
    if len(pts) < MIN_POINTS:
        return empty
    cells = np.floor((pts[:, :2] - near[:2]) / CELL).astype(int)
    lo = cells.min(axis=0)
    grid = np.zeros(tuple(cells.max(axis=0) - lo + 1), dtype=bool)
    grid[tuple((cells - lo).T)] = True
    labels, count = ndimage.label(grid, structure=np.ones((3, 3), dtype=int))
    point_labels = labels[tuple((cells - lo).T)]
    best, best_distance = 0, np.inf
    for label in range(1, count + 1):
        members = pts[point_labels == label]
        if len(members) < MIN_POINTS:
            continue
        d = float(np.min(np.linalg.norm(members[:, :2] - near[:2], axis=1)))
        if d < best_distance:
            best, best_distance = label, d
    return pts[point_labels == best] if best else empty


def align(
    model: NDArray[np.float64], seen: NDArray[np.float64], iterations: int = ALIGN_ITERATIONS
) -> tuple[NDArray[np.float64], float]:
    """Rigidly moves ``model`` onto ``seen`` (each seen point to its nearest model point, Kabsch).

    Args:
        model: The model's points, shape (N, 3).
        seen: The seen points (a partial view), shape (M, 3).
        iterations: Rounds of matching and fitting.

    Returns:
        The rotation, shape (3, 3), and the median distance of the seen points to the moved
        model, metres.
    """
    rotation = np.eye(3)
    moved = model
    centre_seen = seen.mean(axis=0)
    for _ in range(iterations):
        matched = moved[cKDTree(moved).query(seen)[1]]
        centre = matched.mean(axis=0)
        u, _, vt = np.linalg.svd((matched - centre).T @ (seen - centre_seen))
        step = vt.T @ np.diag([1.0, 1.0, float(np.sign(np.linalg.det(vt.T @ u.T)))]) @ u.T
        moved = (moved - centre) @ step.T + centre_seen
        rotation = step @ rotation
    distance = cKDTree(moved).query(seen)[0]
    return rotation, float(np.median(distance))


def seen_through(frame: DepthFrame, planned: NDArray[np.float64], view: NDArray[np.float64]) -> float:
    """The fraction of the planned model's near side that the camera saw past.

    A model point counts where its pixel has a return and it is on the model's near side (within
    :data:`SEEN_PAST` of the nearest model point in its block of :data:`FRONT_BLOCK` pixels). It
    is seen through where the shortest return at its pixel and the pixel's 8 neighbours lies
    :data:`SEEN_PAST` or more beyond it and no seen point lies within :data:`SEEN_NEAR` of it.

    Args:
        frame: The head's capture.
        planned: The model's points in the planned pose, world frame, shape (N, 3).
        view: That capture's points, world frame, shape (M, 3).

    Returns:
        The fraction (NaN: no model point falls on a pixel with a return).
    """
    pixel, z = frame.project(planned)
    if not np.any(pixel >= 0):
        return float("nan")
    width = frame.depth.shape[1]
    block = (pixel // width // FRONT_BLOCK) * (width // FRONT_BLOCK + 1) + (pixel % width) // FRONT_BLOCK
    nearest = np.full(int(block.max()) + 1, np.inf)
    np.minimum.at(nearest, block[pixel >= 0], z[pixel >= 0])
    measured = _nearest_return(frame.depth, np.maximum(pixel, 0))
    judged = (pixel >= 0) & np.isfinite(measured) & (z <= nearest[np.maximum(block, 0)] + SEEN_PAST)
    if not judged.any():
        return float("nan")
    past = np.flatnonzero(judged & (measured > z + SEEN_PAST))
    if len(past):
        lo, hi = planned.min(axis=0) - SEEN_NEAR, planned.max(axis=0) + SEEN_NEAR
        nearby = view[np.all((view >= lo) & (view <= hi), axis=1)]
        if len(nearby):
            distance, _ = cKDTree(nearby).query(planned[past], distance_upper_bound=SEEN_NEAR)
            past = past[~np.isfinite(distance)]
    return len(past) / int(judged.sum())


def _nearest_return(depth: NDArray[np.float64], pixel: NDArray[np.int_]) -> NDArray[np.float64]:
    """The shortest depth at each pixel and its 8 neighbours, shape (N,), metres (NaN: none there).

    A model point at the object's outline falls, rounded, on either side of it. A pixel without
    a return says nothing (NaN); a neighbour without one counts as 0: it may be a surface nearer
    than the Kinect's range, and what hides the model does not count against it.
    """
    h, w = depth.shape
    v, u = np.divmod(pixel, w)
    best = depth[v, u].copy()
    for dv in (-1, 0, 1):
        for du in (-1, 0, 1):
            best = np.minimum(best, depth[np.clip(v + dv, 0, h - 1), np.clip(u + du, 0, w - 1)])
    return np.where(depth[v, u] > 0, best, np.nan)


def look_at_placed(
    view: NDArray[np.float64],
    surface: Surface,
    release: Pose,
    model: ObjectModel,
    before: NDArray[np.float64],
    frame: DepthFrame | None = None,
) -> PlacedLook:
    """Compares what the head sees where the object was set down with the plan.

    Args:
        view: Self-filtered head points looking at the release point, world frame, shape (N, 3).
        surface: The surface.
        release: The planned tool pose at the release, world frame.
        model: The modelled object (tool frame of the gripper that let it go).
        before: Points seen around the site before the release, world frame, shape (M, 3).
        frame: The capture ``view`` came from, for :func:`seen_through` (None: points alone,
            that test not made).
    """
    planned = release.transform_points(model.points)
    expected_top = float(np.max(surface.plane.distances(planned)))
    centre = planned.mean(axis=0)
    cluster = object_cluster(view, surface, centre, before)
    if len(cluster) == 0:
        return PlacedLook(cluster, expected_top, float("nan"))
    through = seen_through(frame, planned, view) if frame is not None else float("nan")
    seen_top = float(np.percentile(surface.plane.distances(cluster), TOP_PERCENTILE))
    off_plan = float(np.median(cKDTree(planned).query(cluster)[0]))
    rotation, off_model = align(planned, cluster)
    up = surface.plane.oriented(np.array([0.0, 0.0, 1.0])).normal
    turned = math.acos(float(np.clip((rotation @ up) @ up / float(up @ up), -1.0, 1.0)))
    logger.info(
        "placed: %d points seen, top %.3f m (model %.3f m), median distance %.4f m; the model "
        "aligned to them tilted %.1f deg, median distance %.4f m; %.0f %% of it seen through",
        len(cluster),
        seen_top,
        expected_top,
        off_plan,
        math.degrees(turned),
        off_model,
        100.0 * through,
    )
    return PlacedLook(cluster, expected_top, seen_top, off_model, turned, off_plan, through)
