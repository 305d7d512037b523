"""RANSAC plane segmentation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.geometry.errors import DegenerateGeometryError, as_points


@dataclass(frozen=True)
class Plane:
    """A plane ``normal . p + offset = 0`` with a unit normal.

    Attributes:
        normal: Unit normal, shape (3,).
        offset: Signed offset, metres.
    """

    normal: NDArray[np.float64]
    offset: float

    def distances(self, points: ArrayLike) -> NDArray[np.float64]:
        """Signed distances of points to the plane, shape (N,), metres."""
        return np.asarray(points, dtype=float) @ self.normal + self.offset

    def oriented(self, up: ArrayLike) -> Plane:
        """The same plane with its normal on the side of ``up``."""
        if float(np.dot(self.normal, np.asarray(up, dtype=float))) < 0:
            return Plane(-self.normal, -self.offset)
        return self


@dataclass(frozen=True)
class PlaneFit:
    """Result of a RANSAC plane fit.

    Attributes:
        plane: The refined plane (least squares over the inliers).
        inliers: Indices of the inlier points, shape (K,).
        iterations: RANSAC iterations run.
    """

    plane: Plane
    inliers: NDArray[np.int_]
    iterations: int


def fit_plane_lstsq(points: ArrayLike) -> Plane:
    """Least-squares plane through >= 3 non-collinear points (smallest singular vector).

    Raises:
        DegenerateGeometryError: For fewer than 3 points or collinear points.
    """
    pts = as_points(points, minimum=3)
    center = pts.mean(axis=0)
    _, s, vt = np.linalg.svd(pts - center, full_matrices=False)
    if s[1] < 1e-9 * max(1.0, s[0]):
        raise DegenerateGeometryError("points are collinear: no unique plane")
    normal = vt[2] / np.linalg.norm(vt[2])
    return Plane(normal, -float(normal @ center))


def ransac_plane(
    points: ArrayLike,
    rng: np.random.Generator,
    threshold: float = 0.01,
    iterations: int = 500,
    min_inliers: int = 3,
) -> PlaneFit:
    """Finds the plane with the most inliers within ``threshold``.

    Samples ``iterations`` triples (vectorized), keeps the best, then refines by least squares over
    its inliers (and recounts them).

    Args:
        points: Points, shape (N, 3), N >= 3.
        rng: Random generator for the samples.
        threshold: Inlier distance, metres.
        iterations: Number of random triples.
        min_inliers: Fewest inliers a plane must have.

    Raises:
        DegenerateGeometryError: If there are too few points, all are collinear, or no plane
            has ``min_inliers`` inliers.
    """
    pts = as_points(points, minimum=3)
    if threshold <= 0 or iterations < 1:
        raise DegenerateGeometryError("threshold must be > 0 and iterations >= 1")
    n = len(pts)
    idx = rng.integers(0, n, size=(iterations, 3))
    a, b, c = pts[idx[:, 0]], pts[idx[:, 1]], pts[idx[:, 2]]
    u, v = b - a, c - a
    normals = np.empty_like(u)  # u x v, written out: np.cross is slow on small arrays
    normals[:, 0] = u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1]
    normals[:, 1] = u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2]
    normals[:, 2] = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    norms = np.linalg.norm(normals, axis=1)
    ok = norms > 1e-12
    if not ok.any():
        raise DegenerateGeometryError("all sampled triples are collinear: no plane")
    normals = normals[ok] / norms[ok, None]
    offsets = -np.sum(normals * a[ok], axis=1)
    best_count, best = -1, 0
    chunk = max(1, int(2e7 // max(n, 1)))
    for start in range(0, len(normals), chunk):
        d = np.abs(pts @ normals[start : start + chunk].T + offsets[start : start + chunk])
        counts = (d < threshold).sum(axis=0)
        j = int(np.argmax(counts))
        if counts[j] > best_count:
            best_count, best = int(counts[j]), start + j
    if best_count < max(3, min_inliers):
        raise DegenerateGeometryError(f"no plane has {min_inliers} inliers within {threshold} m")
    inliers = np.flatnonzero(np.abs(pts @ normals[best] + offsets[best]) < threshold)
    plane = fit_plane_lstsq(pts[inliers])
    refined = np.flatnonzero(np.abs(plane.distances(pts)) < threshold)
    if len(refined) >= len(inliers):
        inliers = refined
    return PlaneFit(plane, inliers, iterations)


def centred_offset(
    plane: Plane, points: ArrayLike, threshold: float, max_shift: float, iterations: int = 20
) -> Plane:
    """The plane moved along its normal to the centre of the band of points around it.

    RANSAC keeps the plane with the most points within its threshold; when the points' spread
    across the plane is wider than that (depth noise and quantization at a few metres), the band
    can sit off-centre, and every inlier with it, by up to the threshold. This moves the plane to
    the mean of the points within ``threshold`` of it, again until it stops moving (a mean shift
    with a flat kernel of half-width ``threshold``), which settles on the densest band.

    Args:
        plane: The plane.
        points: The points of the region, shape (N, 3), metres.
        threshold: The band's half-width, metres.
        max_shift: Farthest the plane may move, metres.
        iterations: Most mean-shift steps.

    Returns:
        The moved plane (the same normal), or ``plane`` where no point lies in the band.
    """
    if threshold <= 0 or max_shift < 0 or iterations < 1:
        raise DegenerateGeometryError(
            f"threshold must be > 0, max_shift >= 0 and iterations >= 1, got {threshold}, "
            f"{max_shift} and {iterations}"
        )
    d = plane.distances(as_points(points, minimum=0))
    d = d[np.abs(d) < max_shift + threshold]
    shift = 0.0
    for _ in range(iterations):
        band = d[np.abs(d - shift) < threshold]
        if len(band) == 0:
            break
        moved = float(np.clip(band.mean(), -max_shift, max_shift))
        settled = abs(moved - shift) < 1e-5
        shift = moved
        if settled:
            break
    return Plane(plane.normal, plane.offset - shift)
