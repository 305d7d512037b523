"""Looking at the object just set down: does it stand as the robot planned?

After the release the head looks at the release point and takes one self-filtered view. The
object's points are the cluster standing on the surface nearest where the model says the
object should be: points over the plane (past the free-space map's standing band), not within
:data:`SEEN_BEFORE` of anything seen before the release, grouped into connected cells of
:data:`CELL`. The robot aligns its model, from the planned release pose, to the cluster
(:func:`align`): an object that tipped over onto another face needs the model tilted far, fits
it badly, stands higher than the model's top, or lies far from where the model should be.
Everything read is the robot's own: its head view, its model and its plan.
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
    """

    points: NDArray[np.float64]
    expected_top: float
    seen_top: float
    off_model: float = float("nan")
    turned: float = float("nan")
    off_plan: float = float("nan")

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


def look_at_placed(
    view: NDArray[np.float64],
    surface: Surface,
    release: Pose,
    model: ObjectModel,
    before: NDArray[np.float64],
) -> PlacedLook:
    """Compares what the head sees where the object was set down with the plan.

    Args:
        view: Self-filtered head points looking at the release point, world frame, shape (N, 3).
        surface: The surface.
        release: The planned tool pose at the release, world frame.
        model: The modelled object (tool frame of the gripper that let it go).
        before: Points seen around the site before the release, world frame, shape (M, 3).
    """
    planned = release.transform_points(model.points)
    expected_top = float(np.max(surface.plane.distances(planned)))
    centre = planned.mean(axis=0)
    cluster = object_cluster(view, surface, centre, before)
    if len(cluster) == 0:
        return PlacedLook(cluster, expected_top, float("nan"))
    seen_top = float(np.percentile(surface.plane.distances(cluster), TOP_PERCENTILE))
    off_plan = float(np.median(cKDTree(planned).query(cluster)[0]))
    rotation, off_model = align(planned, cluster)
    up = surface.plane.normal
    turned = math.acos(float(np.clip((rotation @ up) @ up / float(up @ up), -1.0, 1.0)))
    logger.info(
        "placed: %d points seen, top %.3f m (model %.3f m), median distance %.4f m; the model "
        "aligned to them tilted %.1f deg, median distance %.4f m",
        len(cluster),
        seen_top,
        expected_top,
        off_plan,
        math.degrees(turned),
        off_model,
    )
    return PlacedLook(cluster, expected_top, seen_top, off_model, turned, off_plan)
