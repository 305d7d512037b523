"""The decision environment's view of a surface, and a site selection steered by a decision.

:class:`SteeredSites` wraps a site selection: the site the decision names (by position) goes first,
with the roll it names (or the placer's own roll order), and every site the wrapped selection
offers follows in its order, so the placer's fallbacks are the thesis's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface
from placebench.placing.site_selection import PlacementSite, SiteSelector
from placebench.stable_pose.stable_pose import StablePose


class SteeredSites(SiteSelector):
    """``base``'s sites with a chosen one first (see the module docstring).

    Args:
        base: The site selection followed after the chosen site.
        first: The chosen site's position, world frame, shape (3,) (None: no steering).
        roll: The roll to try there, radians (None: the placer's own order of its rolls).
    """

    name = "steered"

    def __init__(self, base: SiteSelector, first: NDArray[np.float64] | None, roll: float | None) -> None:
        self.base = base
        self.first = first
        self.roll = roll
        self.empty_reason = base.empty_reason  # type: ignore[misc]

    def select(
        self, surface: Surface, pose: StablePose, model: ObjectModel, shoulder: NDArray[np.float64]
    ) -> list[PlacementSite]:
        """The chosen site, then ``base``'s."""
        sites = self.base.select(surface, pose, model, shoulder)
        if self.first is None and self.roll is None:
            return sites
        if self.first is None:
            if not sites:
                return sites
            head = sites[0]
            return [PlacementSite(head.position, head.normal, head.score, (self.roll,)), *sites[1:]]  # type: ignore[arg-type]
        up = surface.plane.normal.copy()
        chosen = PlacementSite(
            np.asarray(self.first, dtype=float), up, np.inf, None if self.roll is None else (self.roll,)
        )
        return [chosen, *sites]


#: Features of a candidate stable pose (:func:`pose_features`).
POSE_FEATURES = 8


def pose_features(pose: StablePose) -> NDArray[np.float64]:
    """A stable pose's features, shape (:data:`POSE_FEATURES`,), from the robot's model only.

    The support normal in the tool frame (3), the algorithm's score, the support polygon's area
    (m^2) and vertex count, the centre of mass's height above the support plane (m), and its
    margin: the distance from its projection to the polygon's nearest edge (m; negative outside).
    """
    n = np.asarray(pose.normal, dtype=float)
    pts = np.asarray(pose.polygon, dtype=float)
    com = np.asarray(pose.com, dtype=float)
    height = float(n @ com + pose.offset)
    area, margin = 0.0, 0.0
    if len(pts) >= 3:
        area = float(abs(np.cross(pts, np.roll(pts, -1, axis=0)).sum(axis=0) @ n) / 2.0)
        foot = com - height * n
        edges = np.roll(pts, -1, axis=0) - pts
        rel = foot - pts
        inward = np.cross(n, edges)  # counter-clockwise about n: points inside
        inward /= np.maximum(np.linalg.norm(inward, axis=1, keepdims=True), 1e-12)
        dist = np.einsum("ij,ij->i", rel, inward)
        sign = 1.0 if dist.mean() >= 0 else -1.0  # the polygon's winding is not guaranteed
        margin = float((sign * dist).min())
    return np.array([*n, float(pose.score), area, float(len(pts)), height, margin])


def site_features(
    site: PlacementSite, surface: Surface, shoulder: NDArray[np.float64]
) -> NDArray[np.float64]:
    """A site's features: (x, y) from the surface's centre, distance from the shoulder (m), score."""
    rel = site.position[:2] - surface.centroid[:2]
    reach = float(np.linalg.norm(site.position[:2] - shoulder[:2]))
    return np.array([rel[0], rel[1], reach, site.score if np.isfinite(site.score) else 0.0])


def free_space_image(surface: Surface, cells: int, size: float) -> NDArray[np.float32]:
    """The free-space map on a ``cells`` x ``cells`` grid, ``size`` m square, around the centre.

    1 where the map says free, 0 elsewhere (occupied, unseen, off the surface).
    """
    fs = surface.free_space
    half = size / 2.0
    axis = np.linspace(-half, half, cells, endpoint=False) + size / cells / 2.0
    gx, gy = np.meshgrid(surface.centroid[0] + axis, surface.centroid[1] + axis, indexing="ij")
    ix = np.floor((gx - fs.origin[0]) / fs.resolution).astype(int)
    iy = np.floor((gy - fs.origin[1]) / fs.resolution).astype(int)
    inside = (ix >= 0) & (iy >= 0) & (ix < fs.free.shape[0]) & (iy < fs.free.shape[1])
    image = np.zeros((cells, cells), np.float32)
    image[inside] = fs.free[ix[inside], iy[inside]]
    return image
