"""An object's footprint on its support plane, and where on a free-space grid it fits.

The footprint is the convex outline of the modelled object's shadow on the plane it rests on, in
the support frame (origin at the centre of mass's projection), grown by a margin (room for the
gripper's fingers beside the object). Turning the support frame by a roll angle about the normal
turns the footprint with it, as :func:`placebench.placing.gripper_poses.placement_tool_pose` does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage

from placebench.geometry.errors import DegenerateGeometryError
from placebench.geometry.hull import convex_hull_2d, polygon_area


@dataclass(frozen=True)
class Footprint:
    """A convex footprint, grown by a margin.

    Attributes:
        polygon: Outline in the support frame's (x, y), counter-clockwise, shape (K, 2), metres.
        margin: Clearance kept around the outline, metres.
    """

    polygon: NDArray[np.float64]
    margin: float = 0.0

    @staticmethod
    def of_points(points_xy: ArrayLike, margin: float = 0.0) -> Footprint:
        """The footprint of points already in the support frame (their (x, y)).

        Raises:
            DegenerateGeometryError: If the points span no area.
        """
        return Footprint(convex_hull_2d(np.asarray(points_xy, dtype=float)[:, :2]), margin)

    @staticmethod
    def disk(area: float, margin: float = 0.0) -> Footprint:
        """A round footprint of ``area`` m^2 (when only the area is known)."""
        if area <= 0:
            raise DegenerateGeometryError(f"a footprint needs a positive area, got {area}")
        r = math.sqrt(area / math.pi)
        a = np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)
        return Footprint(np.column_stack([r * np.cos(a), r * np.sin(a)]), margin)

    @property
    def area(self) -> float:
        """Area of the outline (without the margin), m^2."""
        return float(polygon_area(self.polygon))

    @property
    def radius(self) -> float:
        """Distance from the origin to the farthest point of the grown footprint, metres."""
        return float(np.max(np.linalg.norm(self.polygon, axis=1))) + self.margin

    def rotated(self, roll: float) -> NDArray[np.float64]:
        """The outline turned by ``roll`` about the origin, shape (K, 2)."""
        c, s = math.cos(roll), math.sin(roll)
        return self.polygon @ np.array([[c, s], [-s, c]])

    def kernel(self, resolution: float, roll: float) -> NDArray[np.bool_]:
        """Grid cells (of size ``resolution``) the grown footprint turned by ``roll`` touches.

        Returns:
            A square boolean array of odd side, the origin at its centre cell.
        """
        half = math.ceil(self.radius / resolution) + 1
        ij = np.arange(-half, half + 1) * resolution
        gx, gy = np.meshgrid(ij, ij, indexing="ij")
        pts = np.column_stack([gx.ravel(), gy.ravel()])
        poly = self.rotated(roll)
        # Signed distance to a convex CCW polygon: the largest distance outside any edge.
        edges = np.roll(poly, -1, axis=0) - poly
        normals = np.column_stack([edges[:, 1], -edges[:, 0]])
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
        outside = np.max(np.einsum("nkd,kd->nk", pts[:, None, :] - poly[None], normals), axis=1)
        # A cell is touched when the grown footprint reaches any of it (half a cell's diagonal).
        reach = self.margin + resolution * math.sqrt(0.5)
        return (outside <= reach).reshape(gx.shape)

    def fits(self, free: NDArray[np.bool_], resolution: float, roll: float) -> NDArray[np.bool_]:
        """Cells of a free-space grid where the footprint, centred there, touches only free cells.

        Everything outside the grid counts as blocked (a surface's edge is an obstacle).

        Args:
            free: Free cells, shape (NX, NY).
            resolution: Cell size, metres.
            roll: The footprint's turn, radians.
        """
        if not free.any():
            return np.zeros_like(free)
        return np.asarray(
            ndimage.binary_erosion(free, structure=self.kernel(resolution, roll), border_value=0), dtype=bool
        )

    def fits_anywhere(self, free: NDArray[np.bool_], resolution: float, rolls: int = 10) -> bool:
        """Whether the footprint fits somewhere on the grid at one of ``rolls`` even roll angles."""
        return any(self.fits(free, resolution, 2.0 * math.pi * k / rolls).any() for k in range(rolls))


#: Roll angles tried per surface point by default (the thesis's choice).
DEFAULT_ROLLS = 10


def roll_angles(count: int = DEFAULT_ROLLS) -> tuple[float, ...]:
    """``count`` evenly spaced roll angles in [0, 2 pi), radians.

    Raises:
        ValueError: If ``count`` < 1.
    """
    if count < 1:
        raise ValueError(f"the number of roll angles must be >= 1, got {count}")
    return tuple(2.0 * math.pi * k / count for k in range(count))
