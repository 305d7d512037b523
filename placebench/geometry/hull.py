"""Convex hulls (3-D and 2-D), point-in-polygon and polygon area.

SciPy's Qhull does the hulls; degenerate inputs (too few points, collinear, coplanar) raise
:class:`DegenerateGeometryError` instead of Qhull's errors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull, QhullError

from placebench.geometry.errors import DegenerateGeometryError, as_points


@dataclass(frozen=True)
class Hull3D:
    """A 3-D convex hull with outward-oriented triangles.

    Attributes:
        vertices: Hull vertex coordinates, shape (V, 3).
        triangles: Vertex indices of each facet triangle, shape (F, 3), counter-clockwise seen
            from outside.
        normals: Outward unit normals, shape (F, 3).
        offsets: Plane offsets, ``normals . p + offsets = 0`` on each facet, shape (F,).
        areas: Triangle areas, shape (F,), m^2.
        volume: Enclosed volume, m^3.
    """

    vertices: NDArray[np.float64]
    triangles: NDArray[np.int_]
    normals: NDArray[np.float64]
    offsets: NDArray[np.float64]
    areas: NDArray[np.float64]
    volume: float

    def volume_centroid(self) -> NDArray[np.float64]:
        """Centroid of the enclosed volume (uniform solid), shape (3,)."""
        ref = self.vertices.mean(axis=0)
        tri = self.vertices[self.triangles]
        vol = np.einsum("ij,ij->i", tri[:, 0] - ref, np.cross(tri[:, 1] - ref, tri[:, 2] - ref)) / 6.0
        cents = (tri.sum(axis=1) + ref) / 4.0
        return (vol[:, None] * cents).sum(axis=0) / vol.sum()

    def area_centroid(self) -> NDArray[np.float64]:
        """Area-weighted centroid of the hull's surface triangles (the thesis's Algorithm 4)."""
        cents = self.vertices[self.triangles].mean(axis=1)
        return (self.areas[:, None] * cents).sum(axis=0) / self.areas.sum()

    def contains(self, point: ArrayLike, tol: float = 1e-9) -> bool:
        """Whether a point is inside (or on) the hull."""
        return bool(np.all(self.normals @ np.asarray(point, dtype=float) + self.offsets <= tol))


def convex_hull_3d(points: ArrayLike) -> Hull3D:
    """The convex hull of points in 3-D.

    Raises:
        DegenerateGeometryError: For fewer than 4 points, or points that are collinear or
            coplanar (no volume).
    """
    pts = as_points(points, minimum=4)
    span = np.ptp(pts, axis=0)
    if np.linalg.matrix_rank(pts - pts.mean(axis=0), tol=1e-9 * max(1.0, float(span.max()))) < 3:
        raise DegenerateGeometryError("points are coplanar or collinear: the 3-D hull has no volume")
    try:
        hull = ConvexHull(pts)
    except QhullError as exc:
        raise DegenerateGeometryError(
            f"Qhull could not build a 3-D hull: {str(exc).splitlines()[0]}"
        ) from None
    tri = np.asarray(hull.simplices, dtype=int)
    eq = np.asarray(hull.equations)
    normals, offsets = eq[:, :3], eq[:, 3]
    v = pts[tri]
    cross = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    flip = np.einsum("ij,ij->i", cross, normals) < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    areas = 0.5 * np.linalg.norm(cross, axis=1)
    used, inverse = np.unique(tri, return_inverse=True)
    return Hull3D(pts[used], inverse.reshape(tri.shape), normals, offsets, areas, float(hull.volume))


def convex_hull_2d(points: ArrayLike) -> NDArray[np.float64]:
    """The convex hull of points in the plane, counter-clockwise, shape (K, 2).

    Raises:
        DegenerateGeometryError: For fewer than 3 points or collinear points.
    """
    pts = as_points(points, dim=2, minimum=3)
    try:
        hull = ConvexHull(pts)
    except QhullError:
        raise DegenerateGeometryError("points are collinear: the 2-D hull has no area") from None
    return pts[hull.vertices]  # Qhull returns 2-D hull vertices counter-clockwise


def polygon_area(polygon: ArrayLike) -> float:
    """Area of a simple polygon (shoelace formula), positive for counter-clockwise, m^2."""
    p = as_points(polygon, dim=2, minimum=3, what="polygon")
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def points_in_polygon(points: ArrayLike, polygon: ArrayLike) -> NDArray[np.bool_]:
    """Which 2-D points lie inside a simple polygon (even-odd rule; boundary counts as inside).

    Args:
        points: Points, shape (N, 2).
        polygon: Vertices, shape (K, 2), either orientation.

    Returns:
        Boolean mask, shape (N,).
    """
    pts = as_points(points, dim=2, minimum=0)
    poly = as_points(polygon, dim=2, minimum=3, what="polygon")
    x, y = pts[:, 0:1], pts[:, 1:2]
    x1, y1 = poly[:, 0], poly[:, 1]
    x2, y2 = np.roll(x1, -1), np.roll(y1, -1)
    # Boundary: on a segment within tolerance.
    on_edge = (_edge_distances_sq(pts, poly) < 1e-18).any(axis=1)
    crosses = ((y1 > y) != (y2 > y)) & (x < (x2 - x1) * (y - y1) / np.where(y2 == y1, 1e-30, y2 - y1) + x1)
    inside = (crosses.sum(axis=1) % 2) == 1
    return inside | on_edge


def _edge_distances_sq(pts: NDArray[np.float64], poly: NDArray[np.float64]) -> NDArray[np.float64]:
    """Squared distance of each point (N, 2) to each closed polygon edge (K vertices), (N, K)."""
    x, y = pts[:, 0:1], pts[:, 1:2]
    x1, y1 = poly[:, 0], poly[:, 1]
    seg = np.stack([np.roll(x1, -1) - x1, np.roll(y1, -1) - y1], axis=1)
    length_sq = np.maximum((seg**2).sum(axis=1), 1e-30)
    t = np.clip(((x - x1) * seg[:, 0] + (y - y1) * seg[:, 1]) / length_sq, 0.0, 1.0)
    return np.asarray((x - (x1 + t * seg[:, 0])) ** 2 + (y - (y1 + t * seg[:, 1])) ** 2)


def distance_to_outline(points: ArrayLike, polygon: ArrayLike) -> NDArray[np.float64]:
    """Distance of 2-D points to the nearest edge of a closed polygon (inside or out).

    Args:
        points: Points, shape (N, 2).
        polygon: Vertices, shape (K, 2), either orientation.

    Returns:
        Distances, shape (N,), in the points' units.
    """
    pts = as_points(points, dim=2, minimum=0)
    poly = as_points(polygon, dim=2, minimum=2, what="polygon")
    if len(pts) == 0:
        return np.zeros(0)
    return np.asarray(np.sqrt(_edge_distances_sq(pts, poly).min(axis=1)))


def clip_polygon(polygon: ArrayLike, normal: ArrayLike, offset: float) -> NDArray[np.float64]:
    """The part of a convex 2-D polygon where ``normal . x <= offset`` (Sutherland-Hodgman).

    Args:
        polygon: The polygon's vertices in order, shape (K, 2).
        normal: The half-plane's outward normal, shape (2,).
        offset: Its offset, metres.

    Returns:
        The clipped polygon's vertices in the same order, shape (M, 2); empty (0, 2) where
        nothing is left.
    """
    poly = np.asarray(polygon, dtype=float).reshape(-1, 2)
    n = np.asarray(normal, dtype=float)
    side = poly @ n - offset
    out: list[NDArray[np.float64]] = []
    for i in range(len(poly)):
        j = (i + 1) % len(poly)
        if side[i] <= 0.0:
            out.append(poly[i])
        if (side[i] <= 0.0) != (side[j] <= 0.0):
            t = side[i] / (side[i] - side[j])
            out.append(poly[i] + t * (poly[j] - poly[i]))
    return np.array(out, dtype=float).reshape(-1, 2)
