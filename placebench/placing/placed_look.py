"""Looking at the object just set down: does it stand as the robot planned?

After the release the head looks at the release point and takes one self-filtered view. The
object's points are the cluster standing on the surface nearest where the model says the
object should be: points over the plane (past the free-space map's standing band), not within
:data:`SEEN_BEFORE` of anything seen before the release, grouped into connected cells of
:data:`CELL`. The robot measures how far the cluster's points lie from its model in the planned
release pose (the nearer of the model's hull faces and its points, so that the concave parts
count too): an object that tipped over onto another face lies off it. The tops are recorded
too, not judged. Everything read is the robot's own: its head view,
its model and its plan.
"""

from __future__ import annotations

import logging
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
#: A median distance from the seen points to the model in the planned pose over this means the
#: object does not stand as planned, metres (over 100 trials of objects placed as planned, the
#: largest was 9.7 mm: an object shifts a little in the fingers between its scan and the release).
SHAPE_TOLERANCE = 0.012


@dataclass(frozen=True)
class PlacedLook:
    """What the robot saw of the object it set down.

    Attributes:
        points: The object's seen points, world frame, shape (N, 3) (empty: none found).
        expected_top: The model's top above the plane in the planned pose, metres.
        seen_top: The cluster's top above the plane, metres (NaN: no cluster).
        off_model: Median distance from the seen points to the model's hull (its faces' planes)
            in the planned pose, metres (NaN: no cluster).
    """

    points: NDArray[np.float64]
    expected_top: float
    seen_top: float
    off_model: float = float("nan")

    @property
    def found(self) -> bool:
        """Whether a cluster was seen where the object should be."""
        return len(self.points) > 0

    @property
    def as_planned(self) -> bool:
        """Whether the seen points lie on the model in the planned pose (False: none found).

        Only the shape is judged, not the top: a board over a shelf or the clutter in front
        hides the top of an object standing as planned.
        """
        return self.found and self.off_model <= SHAPE_TOLERANCE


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
    hull = model.hull
    local = release.inverse().transform_points(cluster)
    to_hull = np.abs(np.max(local @ hull.normals.T + hull.offsets, axis=1))
    to_points = cKDTree(model.points).query(local)[0]
    distance = np.minimum(to_hull, to_points)
    off_model = float(np.median(distance))
    logger.info(
        "placed: %d points seen, top %.3f m (model %.3f m), off the model: median %.4f m, %.0f %% over 1 cm",
        len(cluster),
        seen_top,
        expected_top,
        off_model,
        100 * float(np.mean(distance > 0.01)),
    )
    return PlacedLook(cluster, expected_top, seen_top, off_model)
