"""Module 5, ``place``: from a stable pose and a surface to the object set down.

Importing this package registers the built-in site selections (``any-reachable``, ``clearance``)
in :data:`SITE`, the placer (``thesis``) in :data:`PLACE` and the clutter-aware approach
(``room``) in :data:`placebench.motion.approach.APPROACH`.
"""

from placebench.placing.clearance import Clearance
from placebench.placing.placer import PLACE, Placer, PlaceResult, ThesisPlacer
from placebench.placing.room_approach import RoomApproach
from placebench.placing.site_selection import SITE, AnyReachable, PlacementSite, SiteSelector

__all__ = [
    "PLACE",
    "SITE",
    "AnyReachable",
    "Clearance",
    "PlaceResult",
    "PlacementSite",
    "Placer",
    "RoomApproach",
    "SiteSelector",
    "ThesisPlacer",
]
