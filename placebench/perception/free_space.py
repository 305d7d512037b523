"""The free-space map stages 3-5 share, and its raster operations.

A :class:`FreeSpaceMap` is a grid over a surface region: which cells show the bare top
(``free``), which belong to the region (``region``) and which something was seen standing on
(``occupied``). Module 3 builds it, the approach and the placer update it with new views
(:meth:`FreeSpaceMap.seen_again`), and the site selections and the ``room`` approach erode it by
the object's footprint (:func:`fitting_cells`) and rank cells by clearance (:func:`clearance_map`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from placebench.geometry.footprint import Footprint
from placebench.geometry.ransac import Plane

#: Points within this distance of a surface's plane show its bare top, metres.
SURFACE_BAND = 0.01
#: Heights above a surface's plane at which a point shows something standing on it, metres.
STANDING_BAND = (0.015, 0.4)
#: Clearance beyond which cells count as equally clear, metres.
CLEAR_ENOUGH = 0.06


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
        seen, standing = classify_cells(plane, cloud, self.origin, self.resolution, shape)
        occupied = (self.region & ~self.free if self.occupied is None else self.occupied) | standing
        seen = closed_cells(seen)
        region = np.asarray(ndimage.binary_fill_holes(self.region | seen), dtype=bool)
        free = (self.free | seen) & ~occupied
        return replace(self, free=free, region=region, occupied=occupied & region)


def classify_cells(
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


def closed_cells(cells: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """Cells with their speckle closed (a cell between seen cells no downsampled point landed in)."""
    return np.asarray(ndimage.binary_closing(cells, structure=np.ones((3, 3))) | cells, dtype=bool)


def free_space_map(
    plane: Plane, region_xy: NDArray[np.float64], cloud: NDArray[np.float64], grid: float
) -> tuple[FreeSpaceMap, float]:
    """The free-space map of a region of ``plane`` and the region's area, m^2.

    Args:
        plane: The surface's plane (normal up).
        region_xy: The (x, y) of the region's inlier points, shape (N, 2).
        cloud: Every point seen, shape (M, 3): what stands on the region occupies its cells.
        grid: Cell size, metres.
    """
    lo = region_xy.min(axis=0) - grid
    hi = region_xy.max(axis=0) + grid
    shape = tuple(int(n) for n in np.maximum(np.ceil((hi - lo) / grid).astype(int), 1))
    seen = np.zeros(shape, dtype=bool)
    ij = np.clip(np.floor((region_xy - lo) / grid).astype(int), 0, np.asarray(shape) - 1)
    seen[ij[:, 0], ij[:, 1]] = True
    _, occupied = classify_cells(plane, cloud, lo, grid, shape)
    # The region is the seen top with its speckle closed and every hole it encloses filled (what
    # stands on the top, and the shadow behind it, is still the surface). Free is only what was
    # seen bare: a hole's unseen shadow may hide the back of the thing that casts it.
    seen = closed_cells(seen)
    region = np.asarray(ndimage.binary_fill_holes(seen), dtype=bool)
    free = seen & ~occupied
    area = float(region.sum()) * grid * grid
    return FreeSpaceMap(lo, grid, free, region, occupied & region), area


def fitting_cells(
    free: NDArray[np.bool_], resolution: float, footprint: Footprint, rolls: tuple[float, ...]
) -> NDArray[np.bool_]:
    """For each roll, where the footprint fits, shape (len(rolls), NX, NY)."""
    return np.stack([footprint.fits(free, resolution, r) for r in rolls])


def clearance_map(free: NDArray[np.bool_], resolution: float) -> NDArray[np.float64]:
    """Distance from each cell to the nearest blocked cell (off the grid counts), shape (NX, NY), metres."""
    return np.asarray(ndimage.distance_transform_edt(np.pad(free, 1))[1:-1, 1:-1] * resolution)


def clearance_rank(clearance: NDArray[np.float64]) -> NDArray[np.float64]:
    """Clearance in whole centimetres, counted up to :data:`CLEAR_ENOUGH` (the ranking's first key)."""
    return np.floor(np.minimum(clearance, CLEAR_ENOUGH) / 0.01 + 1e-9)
