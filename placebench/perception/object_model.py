"""ObjectModel: what the robot knows about the object in its hand after scanning it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from placebench.exceptions import PlacebenchError
from placebench.geometry.errors import DegenerateGeometryError, as_points
from placebench.geometry.hull import Hull3D, convex_hull_3d
from placebench.robot.names import Side


class ObjectModelError(PlacebenchError):
    """No usable model could be built (too few points, degenerate cloud)."""


class ObjectDroppedError(ObjectModelError):
    """The gripper lost the object while it was being scanned (failure ``dropped_in_transit``)."""


@dataclass(frozen=True)
class ObjectModel:
    """The modelled held object, in the tool frame of the gripper holding it.

    Attributes:
        side: The gripper holding the object.
        points: Merged, filtered model points, shape (N, 3), metres, tool frame.
        hull: Their convex hull.
        mesh: A surface triangulation (the hull's), tool frame.
        com_area_weighted: Centre of mass estimate of the thesis's Algorithm 4 (area-weighted
            centroid of the hull triangles), shape (3,).
        com_volume: Alternative estimate: the hull's volume centroid, shape (3,).
        views: Number of views merged.
    """

    side: Side
    points: NDArray[np.float64]
    hull: Hull3D
    mesh: trimesh.Trimesh
    com_area_weighted: NDArray[np.float64]
    com_volume: NDArray[np.float64]
    views: int

    @property
    def collision_mesh(self) -> trimesh.Trimesh:
        """The mesh to attach to the gripper in the planner's world (the thesis's Algorithm 8)."""
        return self.mesh

    @staticmethod
    def from_points(points: ArrayLike, side: Side, views: int = 1) -> ObjectModel:
        """Builds the model (hull, triangulation, centre-of-mass estimates) from points.

        Raises:
            ObjectModelError: If the points are too few or degenerate for a 3-D hull.
        """
        try:
            pts = as_points(points, minimum=4, what="object model points")
            hull = convex_hull_3d(pts)
        except DegenerateGeometryError as exc:
            raise ObjectModelError(f"cannot model the held object: {exc}") from None
        mesh = trimesh.Trimesh(hull.vertices, hull.triangles, process=False)
        return ObjectModel(side, pts, hull, mesh, hull.area_centroid(), hull.volume_centroid(), views)
