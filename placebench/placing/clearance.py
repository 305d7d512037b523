"""Site selection ``clearance``: places where the object's footprint fits between the clutter.

Beyond the thesis (its future work: clutter-aware placement, keeping off edges). The footprint is
the modelled object's shadow on its support plane in the chosen stable pose, grown by
:data:`FINGER_MARGIN` for the fingers beside it. For each of the roll angles, the free-space map is
eroded by the footprint turned by that roll: a cell remains where the footprint centred there
touches only free cells, so it touches no clutter, no unseen cell and does not cross the
surface's edge (everything off the map is blocked). Candidate cells (a fit at one roll at least,
within reach) are ranked by clearance (the distance from the cell to the nearest blocked cell, in
1 cm steps, counted up to :data:`CLEAR_ENOUGH`: more room than that buys nothing, while a longer
reach costs accuracy), then by closeness to the arm's preferred reach, then by the number of rolls
that fit; each site carries the rolls that fit there, so the placer tries no other.

Where the footprint fits nowhere in reach in any of the stable poses the placer may use, or
where it fits but no candidate there passes (IK, the descent, the opened fingers), rather than
give up (the thesis's ``any-reachable`` sets the object down on such tables and often
succeeds: the margin, the 2 cm cells and the unseen shadows behind the clutter all count against
room), it offers the reachable free cells of most clearance (:meth:`Clearance.crowded`), every
roll, marked ``crowded``; the placer's checks of the arm, the descent and the opened fingers
against what was seen still apply.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.errors import DegenerateGeometryError
from placebench.geometry.footprint import roll_angles
from placebench.geometry.point_cloud import thin_out
from placebench.outcomes import FailureReason
from placebench.perception.free_space import clearance_map, clearance_rank, fitting_cells
from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface
from placebench.placing.site_selection import (
    MAX_SITES,
    SITE_SPACING,
    PlacementSite,
    SiteSelector,
    surface_point,
)
from placebench.robot.limits import MAX_SITE_REACH, PREFERRED_REACH
from placebench.stable_pose.footprint import FINGER_MARGIN, object_footprint
from placebench.stable_pose.stable_pose import StablePose


def _reachable(
    surface: Surface, cells: NDArray[np.bool_], shoulder: NDArray[np.float64]
) -> tuple[NDArray[np.int_], NDArray[np.float64], NDArray[np.float64]]:
    """The cells of ``cells`` whose centre is within :data:`MAX_SITE_REACH` of the shoulder.

    Returns:
        Their indices, shape (K, 2), centres (K, 2) and distances from the shoulder (K,), metres.
    """
    fs = surface.free_space
    ij = np.argwhere(cells)
    xy = fs.origin + (ij + 0.5) * fs.resolution
    reach = np.linalg.norm(xy - shoulder[:2], axis=1)
    ok = reach < MAX_SITE_REACH
    return ij[ok], xy[ok], reach[ok]


class Clearance(SiteSelector):
    """Clutter- and edge-aware site selection (see the module docstring).

    Args:
        margin: Room kept around the object's shadow, metres.
        rolls: Number of roll angles considered.
    """

    name = "clearance"
    empty_reason = FailureReason.NO_ROOM

    def __init__(self, margin: float = FINGER_MARGIN, rolls: int = 10) -> None:
        self.margin = margin
        self.rolls = roll_angles(rolls)

    def select(
        self, surface: Surface, pose: StablePose, model: ObjectModel, shoulder: NDArray[np.float64]
    ) -> list[PlacementSite]:
        """See the module docstring."""
        fs = surface.free_space
        try:
            footprint = object_footprint(model, pose, self.margin)
        except DegenerateGeometryError:
            return []
        fits = fitting_cells(fs.free, fs.resolution, footprint, self.rolls)
        any_fit = np.asarray(fits.any(axis=0), dtype=bool)
        if not any_fit.any():
            return []
        clearance = clearance_map(fs.free, fs.resolution)
        ij, xy, reach = _reachable(surface, any_fit, shoulder)
        if len(ij) == 0:
            return []
        clear = clearance[ij[:, 0], ij[:, 1]]
        count = fits[:, ij[:, 0], ij[:, 1]].sum(axis=0)
        enough = clearance_rank(clear)
        order = np.lexsort((-count, np.round(np.abs(reach - PREFERRED_REACH), 2), -enough))
        ij, xy, clear = ij[order], xy[order], clear[order]
        keep = thin_out(xy, SITE_SPACING, MAX_SITES)
        points = surface_point(surface, xy[keep])
        up = surface.plane.normal
        sites = []
        for k, p in zip(keep, points, strict=True):
            rolls = tuple(r for r, f in zip(self.rolls, fits[:, ij[k, 0], ij[k, 1]], strict=True) if f)
            sites.append(PlacementSite(p, up.copy(), float(clear[k]), rolls))
        return sites

    def crowded(
        self, surface: Surface, pose: StablePose, model: ObjectModel, shoulder: NDArray[np.float64]
    ) -> list[PlacementSite]:
        """The reachable free cells of most clearance, then nearest the preferred reach (any roll)."""
        fs = surface.free_space
        ij, xy, reach = _reachable(surface, fs.free, shoulder)
        if len(ij) == 0:
            return []
        clear = clearance_map(fs.free, fs.resolution)[ij[:, 0], ij[:, 1]]
        order = np.lexsort((np.round(np.abs(reach - PREFERRED_REACH), 2), -np.round(clear, 3)))
        xy, clear = xy[order], clear[order]
        keep = thin_out(xy, SITE_SPACING, MAX_SITES)
        up = surface.plane.normal
        return [
            PlacementSite(p, up.copy(), float(c), None, crowded=True)
            for p, c in zip(surface_point(surface, xy[keep]), clear[keep], strict=True)
        ]
