"""``find_surface=ransac-freespace``: the thesis's search, choosing a surface with room.

The total area of a plane says nothing about whether the object fits between the things on it.
This variant searches as ``ransac`` does, but takes the best-ranked candidate on whose free-space
map the object's footprint (in its chosen stable pose, grown by the finger margin) fits at some
roll angle, passing over crowded surfaces; when surfaces are found but none has room, the failure
is ``no_room``, not a topple later.
"""

from __future__ import annotations

import logging

from placebench.geometry.footprint import Footprint
from placebench.perception.surface import FIND_SURFACE, NoRoomError, RansacSurfaceFinder, Surface

logger = logging.getLogger(__name__)


@FIND_SURFACE.register("ransac-freespace", "ransac, taking the best surface the object's footprint fits on")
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
