"""Module 3's product and plug-in point: the found :class:`Surface` and ``find_surface``.

A :class:`SurfaceFinder` searches the room with the head Kinect and returns a
:class:`SurfaceSearch`: the chosen surface and every point it saw (world frame), which the
approach plans the base's drive around. The thesis's finder is
:class:`~placebench.perception.ransac_surface.RansacSurfaceFinder`.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.exceptions import PlacebenchError
from placebench.geometry.ransac import Plane
from placebench.perception.free_space import FreeSpaceMap

if TYPE_CHECKING:
    from placebench.perception.context import StageContext
    from placebench.robot.interface import RobotInterface


class SurfaceNotFoundError(PlacebenchError):
    """No qualifying placement surface after the full sweep (failure ``surface_not_found``)."""


class NoRoomError(SurfaceNotFoundError):
    """Surfaces were found, but none has room for the object's footprint (failure ``no_room``)."""


@dataclass(frozen=True)
class Surface:
    """A found placement surface (robot's perception, world frame).

    Attributes:
        plane: The plane, normal pointing up (Module 3's output check refuses one pointing down;
            the stages after it read ``plane.normal`` as the surface's up).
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
        """The surface as a slab for the planning world (the thesis's table collision object).

        The hull is computed once per thickness (the placer builds up to six planning worlds on
        one surface); each call gets its own copy.
        """
        slabs: dict[float, trimesh.Trimesh] = self.__dict__.setdefault("_slabs", {})
        if thickness not in slabs:
            top = np.column_stack([self.polygon, np.full(len(self.polygon), self.height)])
            bottom = top - np.array([0.0, 0.0, thickness])
            slabs[thickness] = trimesh.Trimesh(np.vstack([top, bottom])).convex_hull
        hull = slabs[thickness]
        return trimesh.Trimesh(hull.vertices.copy(), hull.faces.copy(), process=False)


@dataclass(frozen=True)
class SurfaceSearch:
    """What a surface search returns.

    Attributes:
        surface: The chosen surface.
        seen: Every point the search saw, world frame, shape (N, 3) (the approach's obstacles).
    """

    surface: Surface
    seen: NDArray[np.float64]


class SurfaceFinder(abc.ABC):
    """Plug-in point ``find_surface``."""

    name: ClassVar[str] = ""

    @abc.abstractmethod
    def run(self, robot: RobotInterface, context: StageContext, rng: np.random.Generator) -> SurfaceSearch:
        """Finds a surface with room for the object's footprint (``context.footprint``).

        Args:
            robot: The robot.
            context: The holding side and the object's footprint in its chosen stable pose.
            rng: The stage's generator.

        Raises:
            SurfaceNotFoundError: If nothing qualifies after the full sweep.
        """
