"""Module 3, ``find_surface=ransac`` and ``ransac-freespace``: searching for a surface (Algorithm 9).

``ransac`` sweeps the head over pan and tilt (turning the base half a turn if nothing qualifies in
front), merges the self-filtered, downsampled views in the world (odometry) frame, and runs
repeated RANSAC plane segmentation (1 cm): a plane is accepted only if its height is reachable,
its normal within a small tilt of vertical and its area at least the object's footprint; else its
inliers are removed and the search goes on. Beyond the thesis, each plane's inliers are split into
connected regions (two tables at one height are two candidates), candidates are scored by free
area and distance, and a 2-D free-space map of the chosen region marks the cells not covered by
objects standing on it. The choice is refined by looking at its centroid and searching again
(3 times), keeping the same surface rather than switching.

``ransac-freespace`` searches the same way but takes the best-ranked candidate on whose free-space
map the object's footprint (grown by the finger margin) fits at some roll angle, passing over
crowded surfaces; when surfaces are found but none has room, the failure is ``no_room``.
"""

from __future__ import annotations

import itertools
import logging
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from placebench.geometry.clustering import euclidean_clusters
from placebench.geometry.errors import DegenerateGeometryError
from placebench.geometry.footprint import Footprint
from placebench.geometry.hull import convex_hull_2d, points_in_polygon
from placebench.geometry.point_cloud import voxel_downsample
from placebench.geometry.pose import PlanarPose
from placebench.geometry.ransac import Plane, centred_offset, ransac_plane
from placebench.perception.free_space import free_space_map
from placebench.perception.self_filter import RobotSelfModel
from placebench.perception.surface import (
    NoRoomError,
    Surface,
    SurfaceFinder,
    SurfaceNotFoundError,
    SurfaceSearch,
)
from placebench.perception.views import capture_cloud

if TYPE_CHECKING:
    from placebench.perception.context import StageContext
    from placebench.robot.interface import RobotInterface

logger = logging.getLogger(__name__)

#: Depth below a plane at which a point shows through a gap between two of its regions, metres.
FRAGMENT_BELOW = 0.05
#: Distance from the joining segment within which such a point counts, metres.
FRAGMENT_CELL = 0.03
#: Farthest a region's plane moves to the centre of its top's points, metres (see _centred_top).
TOP_SHIFT = 0.02
#: Half-width of the band of points whose mean is the top's height, metres (see _centred_top).
TOP_BAND = 0.02


@dataclass(frozen=True)
class SurfaceSearchConfig:
    """Parameters of the search (the thesis's defaults where it gives them).

    Attributes:
        pans: Head pan angles of the sweep, radians.
        tilts: Head tilt angles of the sweep, radians.
        turn_around: Whether to turn the base half a turn and sweep again if nothing qualifies.
        voxel: Downsampling voxel, metres.
        threshold: RANSAC inlier distance, metres.
        iterations: RANSAC iterations per plane.
        max_tilt: Largest tilt of an accepted plane's normal from vertical, radians.
        min_height: Lowest reachable surface, metres.
        max_height: Highest reachable surface, metres.
        cluster_tolerance: Gap that splits a plane's inliers into regions, metres.
        refinements: Look-and-search-again rounds.
        grid: Free-space map cell size, metres.
        max_curvature: Largest |curvature| of a quadratic fit to a region's top, 1/m (flatness test;
            the top: the points within :data:`TOP_BAND` of its centred plane).
        max_fragment_gap: Widest gap between two regions of one plane that are joined into one
            surface when nothing shows through it, metres (see :func:`merge_fragments`).
    """

    pans: tuple[float, ...] = (-1.6, -0.8, 0.0, 0.8, 1.6)
    tilts: tuple[float, ...] = (0.45, 0.9)
    turn_around: bool = True
    voxel: float = 0.02
    threshold: float = 0.01
    iterations: int = 400
    max_tilt: float = math.radians(5.0)
    min_height: float = 0.35
    max_height: float = 1.1
    cluster_tolerance: float = 0.06
    refinements: int = 3
    grid: float = 0.02
    max_curvature: float = 0.3
    max_fragment_gap: float = 0.4


def _curvature(region: NDArray[np.float64]) -> float:
    """Curvature term ``d`` of the fit ``z = a + b x + c y + d (x^2 + y^2)`` to a region, 1/m."""
    xy = region[:, :2] - region[:, :2].mean(axis=0)
    r2 = (xy**2).sum(axis=1)
    design = np.column_stack([np.ones(len(xy)), xy, r2])
    coef, *_ = np.linalg.lstsq(design, region[:, 2], rcond=None)
    return float(coef[3])


def _centred_top(
    plane: Plane, region: NDArray[np.float64], outline: NDArray[np.float64], cloud: NDArray[np.float64]
) -> tuple[Plane, NDArray[np.float64]]:
    """The region's own plane centred on its top, and the points of that top, shape (N, 3).

    The plane has ``plane``'s normal and starts through the region's mean.

    At 2-3 m the Kinect's noise and depth steps spread a top's points over more than the 1 cm
    RANSAC band, and the band with the most points can sit a centimetre below the top, every inlier
    with it (``surfaces`` trials 30, 32 and 185 at 73857e9: 1.25-1.35 cm low, so the judge matched
    no table). :func:`~placebench.geometry.ransac.centred_offset` moves the plane to the centre of
    the cloud's points over the region's outline within :data:`TOP_BAND`. Over the 124 surfaces
    found in 200 ``surfaces`` trials the height error is then at most 3.4 mm (mean absolute
    1.25 mm; README, placing-quality figures).

    The top's points are those over the outline within :data:`TOP_BAND` of the centred plane: the
    flatness test fits them, not the inliers. A 1 cm band of a signage drum's dome is a ring flat
    within 1 cm by construction (its inliers' curvature -0.28 and -0.30 1/m in ``surfaces`` 26 and
    163, under the 0.3 limit); with the 2 cm band the cap shows (-0.62 and -0.86 1/m), while the
    tops of 28 ``surfaces`` and 20 ``clutter`` (level 12) searches stay within 0.06 1/m.
    """
    own = Plane(plane.normal, -float(plane.normal @ region.mean(axis=0)))
    near = cloud[np.abs(own.distances(cloud)) < TOP_SHIFT + TOP_BAND] if len(cloud) else cloud
    over = near[points_in_polygon(near[:, :2], outline)] if len(near) else near
    top = centred_offset(own, over if len(over) else region, TOP_BAND, TOP_SHIFT)
    band = over[np.abs(top.distances(over)) < TOP_BAND] if len(over) else over
    return top, band if len(band) >= 4 else region


def merge_fragments(
    inliers: NDArray[np.float64],
    clusters: list[NDArray[np.int_]],
    plane: Plane,
    cloud: NDArray[np.float64],
    max_gap: float,
) -> list[NDArray[np.int_]]:
    """Joins the regions of one plane that are fragments of one top, cut apart by shadows.

    A crowded table seen from afar breaks into several regions: what stands on it hides the top
    behind it. Two regions are joined when they come within ``max_gap`` of each other and no point
    of the cloud lies below the plane within a cell of the segment joining their closest points
    (between two tables the floor shows through the gap; across one table it cannot).

    Args:
        inliers: The plane's inlier points, shape (N, 3).
        clusters: Index arrays into ``inliers``, one per region.
        plane: The plane (normal up).
        cloud: Every point of the search, shape (M, 3).
        max_gap: Widest gap joined, metres.

    Returns:
        The joined regions' index arrays.
    """
    if len(clusters) < 2:
        return clusters
    below = cloud[plane.distances(cloud) < -FRAGMENT_BELOW][:, :2] if len(cloud) else np.zeros((0, 2))
    below_tree = cKDTree(below) if len(below) else None
    parent = list(range(len(clusters)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    trees = [cKDTree(inliers[c, :2]) for c in clusters]
    for i, j in itertools.combinations(range(len(clusters)), 2):
        if root(i) == root(j):
            continue
        dist, k = trees[j].query(inliers[clusters[i], :2])
        a = int(np.argmin(dist))
        if dist[a] > max_gap:
            continue
        p, q = inliers[clusters[i][a], :2], inliers[clusters[j][int(k[a])], :2]
        steps = np.linspace(0.0, 1.0, max(2, int(np.ceil(dist[a] / 0.01)) + 1))
        segment = p + steps[:, None] * (q - p)
        shows = below_tree is not None and any(
            below_tree.query_ball_point(segment, FRAGMENT_CELL, return_length=True)
        )
        if shows:
            continue  # something below the plane shows through the gap: two separate tops
        parent[root(j)] = root(i)
    groups: dict[int, list[NDArray[np.int_]]] = {}
    for i, c in enumerate(clusters):
        groups.setdefault(root(i), []).append(c)
    return [np.concatenate(g) for g in groups.values()]


class RansacSurfaceFinder(SurfaceFinder):
    """Repeated RANSAC plane search with region splitting and free-space maps."""

    name = "ransac"

    def __init__(self, config: SurfaceSearchConfig | None = None) -> None:
        self.config = config or SurfaceSearchConfig()
        self._robot = RobotSelfModel()

    def candidates(
        self, cloud: NDArray[np.float64], footprint_area: float, rng: np.random.Generator
    ) -> list[Surface]:
        """Every qualifying region of the cloud, best first (free area, then distance)."""
        cfg = self.config
        # Only points within the reachable height band can belong to an accepted plane: the
        # floor and the walls above drop out before RANSAC.
        band = (cloud[:, 2] > cfg.min_height - cfg.threshold) & (cloud[:, 2] < cfg.max_height + cfg.threshold)
        remaining = cloud[band]
        found: list[Surface] = []
        for _ in range(12):
            if len(remaining) < 50:
                break
            try:
                fit = ransac_plane(
                    remaining, rng, threshold=cfg.threshold, iterations=cfg.iterations, min_inliers=30
                )
            except DegenerateGeometryError:
                break
            plane = fit.plane.oriented([0.0, 0.0, 1.0])
            inliers = remaining[fit.inliers]
            remaining = np.delete(remaining, fit.inliers, axis=0)
            tilt = math.acos(min(1.0, float(plane.normal[2])))
            height = float(inliers[:, 2].mean())
            if tilt > cfg.max_tilt or not cfg.min_height <= height <= cfg.max_height:
                continue
            clusters = euclidean_clusters(inliers, cfg.cluster_tolerance, min_size=30)
            for idx in merge_fragments(inliers, clusters, plane, cloud, cfg.max_fragment_gap):
                region = inliers[idx]
                # The region's own height: one plane's inliers can span two tops a few cm apart
                # in height (a slightly tilted fit through a table and a drum beside it), and the
                # mean of all of them is neither top's height.
                region_height = float(region[:, 2].mean())
                if not cfg.min_height <= region_height <= cfg.max_height:
                    continue
                try:
                    outline = convex_hull_2d(region[:, :2])
                except DegenerateGeometryError:
                    continue
                top, top_points = _centred_top(plane, region, outline, cloud)
                if abs(_curvature(top_points)) > cfg.max_curvature:
                    continue  # a rounded top (a signage drum's dome) fits a plane within 1 cm too
                free, area = free_space_map(top, region[:, :2], cloud, cfg.grid)
                if area < footprint_area or free.free_area < footprint_area:
                    continue
                centroid = region.mean(axis=0)
                height = float(-(top.normal[:2] @ centroid[:2] + top.offset) / top.normal[2])
                found.append(Surface(top, height, region, outline, centroid, free, area))
        found.sort(key=lambda s: (-s.free_space.free_area, float(np.linalg.norm(s.centroid[:2]))))
        return found

    def _sweep(self, robot: RobotInterface) -> NDArray[np.float64]:
        cfg = self.config
        clouds = []
        for tilt in cfg.tilts:
            for pan in cfg.pans:
                robot.head.move_to(pan, tilt)
                clouds.append(capture_cloud(robot, self._robot, cfg.voxel))
        cloud = np.vstack([c for c in clouds if len(c)]) if any(len(c) for c in clouds) else np.zeros((0, 3))
        return voxel_downsample(cloud, cfg.voxel) if len(cloud) else cloud

    def choose(self, found: list[Surface], footprint: Footprint) -> Surface:
        """The candidate to take (the thesis: the best-ranked).

        Raises:
            NoRoomError: If a variant finds none of the candidates suitable.
        """
        return found[0]

    def run(self, robot: RobotInterface, context: StageContext, rng: np.random.Generator) -> SurfaceSearch:
        """Sweeps, selects and refines (see the module docstring)."""
        cfg = self.config
        footprint = context.footprint
        footprint_area = footprint.area
        cloud = self._sweep(robot)
        found = self.candidates(cloud, footprint_area, rng)
        if not found and cfg.turn_around:
            pose = robot.base.pose()
            robot.base.go_to(PlanarPose(pose.x, pose.y, pose.yaw + math.pi))
            cloud = np.vstack([cloud, self._sweep(robot)])
            found = self.candidates(cloud, footprint_area, rng)
        if not found:
            raise SurfaceNotFoundError(
                f"no horizontal surface between {cfg.min_height} and {cfg.max_height} m with "
                f"{footprint_area:.3f} m^2 free was found in the sweep"
            )
        chosen = self.choose(found, footprint)
        for _ in range(cfg.refinements):
            robot.head.look_at(chosen.centroid)
            view = capture_cloud(robot, self._robot, cfg.voxel)
            merged = voxel_downsample(np.vstack([cloud, view]), cfg.voxel) if len(view) else cloud
            again = self.candidates(merged, footprint_area, rng)
            same = [
                s
                for s in again
                if abs(s.height - chosen.height) < 0.03
                and points_in_polygon(chosen.centroid[None, :2], s.polygon)[0]
            ]
            if same:  # keep the same surface, never switch to another one
                chosen = max(same, key=lambda s: s.area)
                cloud = merged
        return SurfaceSearch(chosen, cloud)


class RansacFreespaceFinder(RansacSurfaceFinder):
    """Module 3 with a free-space check of each candidate."""

    name = "ransac-freespace"

    def choose(self, found: list[Surface], footprint: Footprint) -> Surface:
        """The best-ranked candidate with room for the footprint.

        Raises:
            NoRoomError: If none has room.
        """
        for index, surface in enumerate(found):
            fs = surface.free_space
            if footprint.fits_anywhere(fs.free, fs.resolution):
                if index:
                    logger.debug("passed over %d crowded surface(s)", index)
                return surface
        raise NoRoomError(
            f"{len(found)} surface(s) found, none with room for the object's footprint "
            f"({footprint.area * 1e4:.0f} cm^2 plus a {footprint.margin * 100:.0f} cm margin)"
        )
