"""Module 3, ``find_surface``: searching the room for a flat placement surface (Algorithm 9).

``ransac`` sweeps the head over pan and tilt (turning the base half a turn if nothing qualifies in
front), merges the self-filtered, downsampled views in the world (odometry) frame, and runs
repeated RANSAC plane segmentation (1 cm): a plane is accepted only if its height is reachable,
its normal within a small tilt of vertical and its area at least the object's footprint; else its
inliers are removed and the search goes on. Beyond the thesis, each plane's inliers are split into
connected regions (two tables at one height are two candidates), candidates are scored by free
area and distance, and a 2-D free-space map of the chosen region marks the cells not covered by
objects standing on it. The choice is refined by looking at its centroid and searching again
(3 times), keeping the same surface rather than switching.
"""

from __future__ import annotations

import abc
import itertools
import logging
import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy import ndimage
from scipy.spatial import cKDTree

from placebench.exceptions import PlacebenchError
from placebench.geometry.clustering import euclidean_clusters
from placebench.geometry.errors import DegenerateGeometryError
from placebench.geometry.footprint import Footprint
from placebench.geometry.hull import convex_hull_2d, points_in_polygon
from placebench.geometry.point_cloud import voxel_downsample
from placebench.geometry.pose import PlanarPose
from placebench.geometry.ransac import Plane, ransac_plane
from placebench.perception.depth_camera import DepthMode
from placebench.perception.self_filter import RobotSelfModel, self_filter_mask
from placebench.pipeline.registry import Registry
from placebench.robot.names import Side

if TYPE_CHECKING:
    from placebench.pipeline.robot_interface import RobotInterface

logger = logging.getLogger(__name__)

#: Points this close to a gripper's tool frame belong to what it holds, metres.
HAND_RADIUS = 0.25
#: Points within this distance of a surface's plane show its bare top, metres.
SURFACE_BAND = 0.01
#: Heights above a surface's plane at which a point shows something standing on it, metres.
STANDING_BAND = (0.015, 0.4)
#: Depth below a plane at which a point shows through a gap between two of its regions, metres.
FRAGMENT_BELOW = 0.05
#: Distance from the joining segment within which such a point counts, metres.
FRAGMENT_CELL = 0.03


class SurfaceNotFoundError(PlacebenchError):
    """No qualifying placement surface after the full sweep (failure ``surface_not_found``)."""


class NoRoomError(SurfaceNotFoundError):
    """Surfaces were found, but none has room for the object's footprint (failure ``no_room``)."""


@dataclass(frozen=True)
class FreeSpaceMap:
    """Free cells of a surface region.

    Attributes:
        origin: World (x, y) of cell (0, 0)'s corner, metres.
        resolution: Cell size, metres.
        free: True where the bare surface is seen and nothing stands on it, shape (NX, NY).
        region: True where the cell belongs to the surface region (holes enclosed by the seen top
            included, seen or not), shape (NX, NY).
        occupied: True where something was seen standing on the surface, shape (NX, NY) (None:
            not recorded, read as ``region & ~free``).
    """

    origin: NDArray[np.float64]
    resolution: float
    free: NDArray[np.bool_]
    region: NDArray[np.bool_]
    occupied: NDArray[np.bool_] | None = None

    @property
    def free_area(self) -> float:
        """Free area, m^2."""
        return float(self.free.sum()) * self.resolution**2

    def cell_centers(self, mask: NDArray[np.bool_]) -> NDArray[np.float64]:
        """World (x, y) of the centres of the cells in ``mask``, shape (K, 2)."""
        ij = np.argwhere(mask)
        return self.origin + (ij + 0.5) * self.resolution

    def seen_again(self, plane: Plane, cloud: NDArray[np.float64]) -> FreeSpaceMap:
        """This map updated with another view of the surface (world frame points, shape (N, 3)).

        A cell the new view sees bare becomes free and part of the region (within the grid's
        extent: a view adds knowledge of the top, not more top); a cell where either view saw
        something standing stays or becomes occupied (clutter does not move away by itself).
        """
        shape = self.free.shape
        seen, standing = _classify_cells(plane, cloud, self.origin, self.resolution, shape)
        occupied = (self.region & ~self.free if self.occupied is None else self.occupied) | standing
        seen = _closed(seen)
        region = np.asarray(ndimage.binary_fill_holes(self.region | seen), dtype=bool)
        free = (self.free | seen) & ~occupied
        return replace(self, free=free, region=region, occupied=occupied & region)


@dataclass(frozen=True)
class Surface:
    """A found placement surface (robot's perception, world frame).

    Attributes:
        plane: The plane, normal pointing up.
        height: Height of the plane at its centroid, metres.
        points: Inlier points of the region, shape (N, 3).
        polygon: Outline (2-D hull of the region), shape (K, 2), counter-clockwise.
        centroid: Centroid of the region's points, shape (3,).
        free_space: The free-space map.
        area: Area of the region (occupied grid cells), m^2.
    """

    plane: Plane
    height: float
    points: NDArray[np.float64]
    polygon: NDArray[np.float64]
    centroid: NDArray[np.float64]
    free_space: FreeSpaceMap
    area: float

    def survey_points(self) -> NDArray[np.float64]:
        """Where to look to see the whole top, shape (3, 3) (world frame, on the surface).

        The centroid, then the two ends of the outline's longest diagonal.
        """
        outline = self.polygon
        far = np.linalg.norm(outline[:, None] - outline[None], axis=2)
        i, j = np.unravel_index(int(np.argmax(far)), far.shape)
        xy = np.stack([self.centroid[:2], outline[i], outline[j]])
        return np.column_stack([xy, np.full(3, self.height)])

    def collision_mesh(self, thickness: float = 0.04) -> trimesh.Trimesh:
        """The surface as a slab for the planning world (the thesis's table collision object)."""
        top = np.column_stack([self.polygon, np.full(len(self.polygon), self.height)])
        bottom = top - np.array([0.0, 0.0, thickness])
        return trimesh.Trimesh(np.vstack([top, bottom])).convex_hull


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
        max_curvature: Largest |curvature| of a quadratic fit to a region, 1/m (flatness test).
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


class SurfaceFinder(abc.ABC):
    """Plug-in point ``find_surface``."""

    name: ClassVar[str] = ""

    @abc.abstractmethod
    def run(self, robot: RobotInterface, footprint: Footprint, rng: np.random.Generator) -> Surface:
        """Finds a surface with room for the object's ``footprint`` (in its chosen stable pose).

        Raises:
            SurfaceNotFoundError: If nothing qualifies after the full sweep.
        """


FIND_SURFACE = Registry[SurfaceFinder]("find_surface", SurfaceFinder)  # type: ignore[type-abstract]


def capture_cloud(
    robot: RobotInterface, self_model: RobotSelfModel, rng: np.random.Generator, voxel: float
) -> NDArray[np.float64]:
    """One head view in the world frame: self-filtered, without what the hands hold, downsampled."""
    frame = robot.capture(rng, DepthMode.NORMAL)
    pts, _ = frame.world_points()
    self_model.update(robot.joint_states())
    pts = pts[self_filter_mask(self_model, pts)]
    # Whatever is in a hand is the robot's own (the held object is not a surface or an obstacle).
    for side in Side:
        tool = robot.arm(side).tool_pose().position
        pts = pts[np.linalg.norm(pts - tool, axis=1) > HAND_RADIUS]
    return voxel_downsample(pts, voxel) if len(pts) else pts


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


def _classify_cells(
    plane: Plane,
    cloud: NDArray[np.float64],
    origin: NDArray[np.float64],
    grid: float,
    shape: tuple[int, ...],
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Cells of a grid where ``cloud`` shows the bare plane, and cells where it shows something on it."""
    seen = np.zeros(shape, dtype=bool)
    standing = np.zeros(shape, dtype=bool)
    if len(cloud) == 0:
        return seen, standing
    above = plane.distances(cloud)
    for mask, where in (
        (np.abs(above) <= SURFACE_BAND, seen),
        ((above > STANDING_BAND[0]) & (above < STANDING_BAND[1]), standing),
    ):
        ij = np.floor((cloud[mask, :2] - origin) / grid).astype(int)
        ok = np.all((ij >= 0) & (ij < np.asarray(shape)), axis=1)
        where[ij[ok, 0], ij[ok, 1]] = True
    return seen, standing


def _closed(cells: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """Cells with their speckle closed (a cell between seen cells no downsampled point landed in)."""
    return np.asarray(ndimage.binary_closing(cells, structure=np.ones((3, 3))) | cells, dtype=bool)


def _free_space(
    plane: Plane, region_xy: NDArray[np.float64], cloud: NDArray[np.float64], grid: float
) -> tuple[FreeSpaceMap, float]:
    lo = region_xy.min(axis=0) - grid
    hi = region_xy.max(axis=0) + grid
    shape = tuple(int(n) for n in np.maximum(np.ceil((hi - lo) / grid).astype(int), 1))
    seen = np.zeros(shape, dtype=bool)
    ij = np.clip(np.floor((region_xy - lo) / grid).astype(int), 0, np.asarray(shape) - 1)
    seen[ij[:, 0], ij[:, 1]] = True
    _, occupied = _classify_cells(plane, cloud, lo, grid, shape)
    # The region is the seen top with its speckle closed and every hole it encloses filled (what
    # stands on the top, and the shadow behind it, is still the surface). Free is only what was
    # seen bare: a hole's unseen shadow may hide the back of the thing that casts it.
    seen = _closed(seen)
    region = np.asarray(ndimage.binary_fill_holes(seen), dtype=bool)
    free = seen & ~occupied
    area = float(region.sum()) * grid * grid
    return FreeSpaceMap(lo, grid, free, region, occupied & region), area


@FIND_SURFACE.register("ransac", "the thesis's repeated RANSAC over a head sweep, regions and free space")
class RansacSurfaceFinder(SurfaceFinder):
    """Repeated RANSAC plane search with region splitting and free-space maps."""

    name = "ransac"

    def __init__(self, config: SurfaceSearchConfig | None = None) -> None:
        self.config = config or SurfaceSearchConfig()
        self._robot = RobotSelfModel()
        #: Every point of the last search (world frame), for the approach's obstacle map.
        self.last_cloud: NDArray[np.float64] = np.zeros((0, 3))

    last_cloud: NDArray[np.float64] = np.zeros((0, 3))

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
                try:
                    outline = convex_hull_2d(region[:, :2])
                except DegenerateGeometryError:
                    continue
                if abs(_curvature(region)) > cfg.max_curvature:
                    continue  # a rounded top (a signage drum's dome) fits a plane within 1 cm too
                free, area = _free_space(plane, region[:, :2], cloud, cfg.grid)
                if area < footprint_area or free.free_area < footprint_area:
                    continue
                found.append(Surface(plane, height, region, outline, region.mean(axis=0), free, area))
        found.sort(key=lambda s: (-s.free_space.free_area, float(np.linalg.norm(s.centroid[:2]))))
        return found

    def _sweep(self, robot: RobotInterface, rng: np.random.Generator) -> NDArray[np.float64]:
        cfg = self.config
        clouds = []
        for tilt in cfg.tilts:
            for pan in cfg.pans:
                robot.head.move_to(pan, tilt)
                clouds.append(capture_cloud(robot, self._robot, rng, cfg.voxel))
        cloud = np.vstack([c for c in clouds if len(c)]) if any(len(c) for c in clouds) else np.zeros((0, 3))
        return voxel_downsample(cloud, cfg.voxel) if len(cloud) else cloud

    def choose(self, found: list[Surface], footprint: Footprint) -> Surface:
        """The candidate to take (the thesis: the best-ranked).

        Raises:
            NoRoomError: If a variant finds none of the candidates suitable.
        """
        return found[0]

    def run(self, robot: RobotInterface, footprint: Footprint, rng: np.random.Generator) -> Surface:
        """Sweeps, selects and refines (see the module docstring)."""
        cfg = self.config
        footprint_area = footprint.area
        cloud = self._sweep(robot, rng)
        found = self.candidates(cloud, footprint_area, rng)
        if not found and cfg.turn_around:
            pose = robot.base.pose()
            robot.base.go_to(PlanarPose(pose.x, pose.y, pose.yaw + math.pi))
            cloud = np.vstack([cloud, self._sweep(robot, rng)])
            found = self.candidates(cloud, footprint_area, rng)
        if not found:
            raise SurfaceNotFoundError(
                f"no horizontal surface between {cfg.min_height} and {cfg.max_height} m with "
                f"{footprint_area:.3f} m^2 free was found in the sweep"
            )
        chosen = self.choose(found, footprint)
        for _ in range(cfg.refinements):
            robot.head.look_at(chosen.centroid)
            view = capture_cloud(robot, self._robot, rng, cfg.voxel)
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
        self.last_cloud = cloud
        return chosen
