"""The plug-in point ``site``: where on the found surface to set the object down.

``any-reachable`` is the thesis's choice: every point of the surface the arm can reach, in a
fixed order, with no regard for clutter or edges (its failures were "almost exclusively" a bad
spot). The candidates are the free cells of the surface's free-space map whose centre lies within
the arm's reach of the shoulder, in a fixed order: nearest the centroid of the surface's points
first (the thesis started from its plane's points; its centroid is the natural fixed start). They
are thinned so that no two are closer than :data:`SITE_SPACING` (trying neighbouring cells would
repeat the same failure). Nothing here looks at clutter or at the distance to an edge.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.point_cloud import thin_out
from placebench.outcomes import FailureReason
from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface
from placebench.robot.limits import MAX_SITE_REACH
from placebench.stable_pose.stable_pose import StablePose

#: Smallest distance between two offered sites, metres.
SITE_SPACING = 0.05
#: Sites offered at most.
MAX_SITES = 12


@dataclass(frozen=True)
class PlacementSite:
    """A point of the surface to put the support frame's origin on (world frame).

    Attributes:
        position: The point on the surface plane, shape (3,), metres.
        normal: The surface normal there (up), shape (3,).
        score: Selection score (higher is tried first).
        rolls: Roll angles about the normal to try here, radians (None: the placer's default).
        crowded: Whether it is offered for want of room (:meth:`SiteSelector.crowded`).
    """

    position: NDArray[np.float64]
    normal: NDArray[np.float64]
    score: float
    rolls: tuple[float, ...] | None = None
    crowded: bool = False


class SiteSelector(abc.ABC):
    """Plug-in point ``site``: rank the places on a surface where the object may go.

    Attributes:
        name: The registered name.
        empty_reason: The failure when :meth:`select` offers nothing.
    """

    name: ClassVar[str] = ""
    empty_reason: ClassVar[FailureReason] = FailureReason.NO_SITE

    @abc.abstractmethod
    def select(
        self, surface: Surface, pose: StablePose, model: ObjectModel, shoulder: NDArray[np.float64]
    ) -> list[PlacementSite]:
        """Candidate sites, best first (may be empty).

        Args:
            surface: The found surface (world frame, with its free-space map).
            pose: The chosen stable pose (tool frame).
            model: The modelled object (tool frame).
            shoulder: World position of the placing arm's shoulder, shape (3,).
        """

    def crowded(
        self, surface: Surface, pose: StablePose, model: ObjectModel, shoulder: NDArray[np.float64]
    ) -> list[PlacementSite]:
        """Sites to try where no stable pose has a feasible candidate at :meth:`select`'s, best first.

        The arguments are :meth:`select`'s. A selection that refuses crowded places
        (``empty_reason`` ``no_room``) may offer its least crowded ones here rather than give up;
        by default it offers none, and the lack of room is the trial's failure.
        """
        return []


def surface_point(surface: Surface, xy: NDArray[np.float64]) -> NDArray[np.float64]:
    """Points of the surface plane above world ``xy`` (shape (K, 2)), shape (K, 3)."""
    n = surface.plane.normal
    z = -(surface.plane.offset + xy @ n[:2]) / n[2]
    return np.column_stack([xy, z])


class AnyReachable(SiteSelector):
    """Every reachable free cell, nearest the surface's centroid first."""

    name = "any-reachable"

    def select(
        self, surface: Surface, pose: StablePose, model: ObjectModel, shoulder: NDArray[np.float64]
    ) -> list[PlacementSite]:
        """See the module docstring."""
        xy = surface.free_space.cell_centers(surface.free_space.free)
        if len(xy) == 0:
            return []
        xy = xy[np.linalg.norm(xy - shoulder[:2], axis=1) < MAX_SITE_REACH]
        if len(xy) == 0:
            return []
        centre = np.linalg.norm(xy - surface.centroid[:2], axis=1)
        order = np.lexsort((xy[:, 1], xy[:, 0], centre))
        xy, centre = xy[order], centre[order]
        keep = thin_out(xy, SITE_SPACING, MAX_SITES)
        points = surface_point(surface, xy[keep])
        up = surface.plane.normal
        return [PlacementSite(p, up.copy(), -float(c)) for p, c in zip(points, centre[keep], strict=True)]
