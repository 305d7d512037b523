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
import logging
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy import ndimage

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
        free: True where the surface is seen and nothing stands on it, shape (NX, NY).
        region: True where the cell belongs to the surface region, shape (NX, NY).
    """

    origin: NDArray[np.float64]
    resolution: float
    free: NDArray[np.bool_]
    region: NDArray[np.bool_]

    @property
    def free_area(self) -> float:
        """Free area, m^2."""
        return float(self.free.sum()) * self.resolution**2

    def cell_centers(self, mask: NDArray[np.bool_]) -> NDArray[np.float64]:
        """World (x, y) of the centres of the cells in ``mask``, shape (K, 2)."""
        ij = np.argwhere(mask)
        return self.origin + (ij + 0.5) * self.resolution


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


def _capture(
    robot: RobotInterface, self_model: RobotSelfModel, rng: np.random.Generator, voxel: float
) -> NDArray[np.float64]:
    frame = robot.capture(rng, DepthMode.NORMAL)
    pts, _ = frame.world_points()
    self_model.update(robot.joint_states())
    pts = pts[self_filter_mask(self_model, pts)]
    # Whatever is in a hand is the robot's own (the held object is not a surface or an obstacle).
    for side in Side:
        tool = robot.arm(side).tool_pose().position
        pts = pts[np.linalg.norm(pts - tool, axis=1) > HAND_RADIUS]
    return voxel_downsample(pts, voxel) if len(pts) else pts


def _free_space(
    plane: Plane, region_xy: NDArray[np.float64], cloud: NDArray[np.float64], grid: float
) -> tuple[FreeSpaceMap, float]:
    lo = region_xy.min(axis=0) - grid
    hi = region_xy.max(axis=0) + grid
    shape = np.maximum(np.ceil((hi - lo) / grid).astype(int), 1)
    region = np.zeros(shape, dtype=bool)
    ij = np.clip(np.floor((region_xy - lo) / grid).astype(int), 0, shape - 1)
    region[ij[:, 0], ij[:, 1]] = True
    occupied = np.zeros(shape, dtype=bool)
    above = plane.distances(cloud)
    standing = cloud[(above > 0.015) & (above < 0.4)]
    if len(standing):
        sij = np.floor((standing[:, :2] - lo) / grid).astype(int)
        ok = np.all((sij >= 0) & (sij < shape), axis=1)
        occupied[sij[ok, 0], sij[ok, 1]] = True
    # The region is the seen top with its speckle closed: a cell between seen cells that no
    # downsampled point happened to land in, or any hole enclosed by the top, is part of it.
    region = ndimage.binary_fill_holes(ndimage.binary_closing(region, structure=np.ones((3, 3))) | region)
    # Free: on the region with nothing standing on it. Cells under objects are not; the shadow
    # beyond the top's seen outline is not part of the region at all.
    free = region & ~occupied
    area = float(region.sum()) * grid * grid
    return FreeSpaceMap(lo, grid, free, region), area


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
            for idx in euclidean_clusters(inliers, cfg.cluster_tolerance, min_size=30):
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
                clouds.append(_capture(robot, self._robot, rng, cfg.voxel))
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
            view = _capture(robot, self._robot, rng, cfg.voxel)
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
