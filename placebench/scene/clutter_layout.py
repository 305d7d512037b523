"""Where clutter goes on a surface: random sequential packing of the items' real footprints.

Each clutter item is drawn (object, resting pose, heading) and put at a cell drawn uniformly from
every cell of a 1 cm grid of the surface's top where its footprint (the convex outline of its
shadow in that pose, grown by half of :data:`CLUTTER_GAP`) touches neither an earlier item's grown
footprint nor the band of :data:`CLUTTER_GAP` / 2 along the edge. Items therefore stand at least
about :data:`CLUTTER_GAP` apart and from the edge, and a table fills up to the density a person
clearing a spot would call crowded: the grid admits every gap the footprints leave, where placing
by bounding circles (the earlier layout) left the outline of a long object's circle empty.

The covered fraction of the top (the sum of the outlines' areas over the top's area) is ground
truth, reported per trial as ``clutter_coverage`` so that results can be broken down by how
crowded a table really was, not only by the requested item count.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.footprint import Footprint
from placebench.geometry.hull import polygon_area

#: Gap kept between clutter footprints and from the surface edge, metres.
CLUTTER_GAP = 0.02
#: Cell size of the layout grid, metres.
LAYOUT_RESOLUTION = 0.01


class SurfaceLayout:
    """The occupancy of one surface's top while clutter is laid out on it.

    Args:
        polygon: The top's outline in the world xy plane, counter-clockwise, shape (K, 2), metres.
        gap: Gap kept between footprints and from the edge, metres.
        resolution: Grid cell size, metres.
    """

    def __init__(
        self, polygon: NDArray[np.float64], gap: float = CLUTTER_GAP, resolution: float = LAYOUT_RESOLUTION
    ) -> None:
        self.polygon = np.asarray(polygon, dtype=float)
        self.gap = gap
        self.resolution = resolution
        self.origin = self.polygon.min(axis=0)
        shape = np.ceil((self.polygon.max(axis=0) - self.origin) / resolution).astype(int)
        centres = self._centres(np.indices(tuple(shape)).reshape(2, -1).T)
        self.inside = (_outside_distance(self.polygon, centres) <= -gap / 2).reshape(tuple(shape))
        self.occupied = np.zeros(tuple(shape), dtype=bool)
        self.covered_area = 0.0

    def _centres(self, ij: NDArray[np.int_]) -> NDArray[np.float64]:
        return self.origin + (np.asarray(ij, dtype=float) + 0.5) * self.resolution

    @property
    def coverage(self) -> float:
        """Fraction of the top covered by the footprints placed so far (without the gap)."""
        return self.covered_area / float(polygon_area(self.polygon))

    def place(self, outline_xy: NDArray[np.float64], rng: np.random.Generator) -> NDArray[np.float64] | None:
        """Puts an item whose footprint is ``outline_xy`` at a random cell where it fits.

        Args:
            outline_xy: The item's shadow in its resting pose and heading, relative to the point
                to be placed (its body origin), shape (M, 2), metres.
            rng: The trial's generator.

        Returns:
            The world xy of that point, shape (2,), or None when the item fits nowhere.
        """
        footprint = Footprint.of_points(outline_xy, self.gap / 2)
        fits = footprint.fits(self.inside & ~self.occupied, self.resolution, 0.0)
        cells = np.argwhere(fits)
        if len(cells) == 0:
            return None
        i, j = cells[int(rng.integers(len(cells)))]
        kernel = footprint.kernel(self.resolution, 0.0)
        h = kernel.shape[0] // 2
        nx, ny = self.occupied.shape
        lo_i, lo_j = max(i - h, 0), max(j - h, 0)
        hi_i, hi_j = min(i + h + 1, nx), min(j + h + 1, ny)
        stamp = kernel[lo_i - i + h : hi_i - i + h, lo_j - j + h : hi_j - j + h]
        self.occupied[lo_i:hi_i, lo_j:hi_j] |= stamp
        self.covered_area += footprint.area
        return self._centres(np.array([i, j]))


def _outside_distance(polygon: NDArray[np.float64], points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Signed distance of ``points`` (N, 2) outside a convex CCW polygon's edges (negative inside)."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    normals = np.column_stack([edges[:, 1], -edges[:, 0]])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    return np.max(np.einsum("nkd,kd->nk", points[:, None, :] - polygon[None], normals), axis=1)
