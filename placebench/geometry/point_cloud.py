"""Point-cloud filters: voxel-grid downsampling, radius and statistical outlier removal, neighbours.

Vectorized NumPy with SciPy's ``cKDTree`` for neighbour queries (a well-kept, compiled KD-tree;
Open3D would add a heavy dependency for the same operations); the voxel grid's representative
points in one compiled pass (:mod:`~placebench.geometry.voxel_kernel`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from placebench.geometry.errors import DegenerateGeometryError, as_points
from placebench.geometry.voxel_kernel import nearest_to_voxel_means


def voxel_groups(
    points: ArrayLike, voxel: float
) -> tuple[NDArray[np.int_], NDArray[np.int_], NDArray[np.float64]]:
    """The points grouped by the occupied cells of a voxel grid.

    Args:
        points: Points, shape (N, 3), metres (N >= 1).
        voxel: Voxel edge length, metres (> 0).

    Returns:
        Each point's voxel, shape (N,) (voxels numbered in grid order); each voxel's number of
        points, shape (M,), and the mean of its points, shape (M, 3), metres.
    """
    pts = as_points(points, minimum=1)
    keys = np.floor(pts / voxel).astype(np.int64)
    keys -= keys.min(axis=0)
    dims = keys.max(axis=0) + 1
    if float(np.prod(dims.astype(float))) < 2**62:  # one integer per voxel: a fast 1-D unique
        flat = (keys[:, 0] * dims[1] + keys[:, 1]) * dims[2] + keys[:, 2]
        _, inverse, counts = np.unique(flat, return_inverse=True, return_counts=True)
    else:
        _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    # Per-voxel sums, accumulated in input order as np.add.at would (bincount is its fast form).
    sums = np.stack(
        [np.bincount(inverse, weights=pts[:, a], minlength=len(counts)) for a in range(3)], axis=1
    )
    return inverse, counts, sums / counts[:, None]


def voxel_downsample_indices(points: ArrayLike, voxel: float) -> NDArray[np.int_]:
    """Indices of one representative point per occupied voxel (the one nearest the voxel's mean).

    Keeping real points (not centroids) lets per-point data (labels, normals) follow.

    Args:
        points: Points, shape (N, 3), metres.
        voxel: Voxel edge length, metres (> 0).

    Returns:
        Sorted indices into ``points``, shape (M,), M <= N.
    """
    pts = as_points(points, minimum=0)
    if voxel <= 0 or not np.isfinite(voxel):
        raise DegenerateGeometryError(f"voxel size must be > 0, got {voxel}")
    if len(pts) == 0:
        return np.zeros(0, dtype=int)
    chosen = nearest_to_voxel_means(np.ascontiguousarray(pts), float(voxel))
    if chosen.size:
        return chosen
    return _nearest_by_arrays(pts, voxel)  # 2**62 cells or more: no int64 key per cell


def _nearest_by_arrays(pts: NDArray[np.float64], voxel: float) -> NDArray[np.int_]:
    """:func:`voxel_downsample_indices` in NumPy (any extent; the compiled form's specification)."""
    inverse, counts, means = voxel_groups(pts, voxel)
    dist = np.linalg.norm(pts - means[inverse], axis=1)
    # Per voxel, the nearest point; of equally near ones, the first. Minima are exact, so this is
    # what sorting by (voxel, distance, index) picks, without a second sort of every point.
    nearest = np.full(len(counts), np.inf)
    np.minimum.at(nearest, inverse, dist)
    ties = np.flatnonzero(dist == nearest[inverse])
    chosen = np.full(len(counts), len(pts))
    np.minimum.at(chosen, inverse[ties], ties)
    return np.sort(chosen)


def voxel_downsample(points: ArrayLike, voxel: float) -> NDArray[np.float64]:
    """One point per occupied voxel (see :func:`voxel_downsample_indices`), shape (M, 3)."""
    pts = as_points(points, minimum=0)
    return pts[voxel_downsample_indices(pts, voxel)]


def radius_outlier_mask(points: ArrayLike, radius: float, min_neighbors: int) -> NDArray[np.bool_]:
    """Which points have at least ``min_neighbors`` other points within ``radius`` (kept = True)."""
    pts = as_points(points, minimum=0)
    if len(pts) == 0:
        return np.zeros(0, dtype=bool)
    tree = cKDTree(pts)
    counts = np.asarray(tree.query_ball_point(pts, r=radius, return_length=True)) - 1
    return counts >= min_neighbors


def statistical_outlier_mask(points: ArrayLike, k: int = 16, std_ratio: float = 2.0) -> NDArray[np.bool_]:
    """PCL's statistical outlier removal (kept = True).

    Keeps points whose mean distance to their ``k`` nearest neighbours is within ``std_ratio``
    standard deviations of the cloud's mean.
    """
    pts = as_points(points, minimum=0)
    if len(pts) <= k:
        return np.ones(len(pts), dtype=bool)
    dist, _ = cKDTree(pts).query(pts, k=k + 1)
    mean = dist[:, 1:].mean(axis=1)
    return mean <= mean.mean() + std_ratio * mean.std()


def nearest_neighbors(
    points: ArrayLike, queries: ArrayLike, k: int = 1
) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
    """Distances and indices of the ``k`` nearest ``points`` to each query (KD-tree).

    Returns:
        ``(dist, index)``, each of shape (Q,) for k = 1, else (Q, k).
    """
    pts = as_points(points, minimum=1, what="points")
    q = as_points(queries, minimum=0, what="queries")
    dist, idx = cKDTree(pts).query(q, k=k)
    return np.asarray(dist, dtype=float), np.asarray(idx, dtype=int)


def thin_out(points: NDArray[np.float64], spacing: float, limit: int) -> list[int]:
    """Indices of ``points`` (in their order) keeping none within ``spacing`` of a kept one."""
    kept: list[int] = []
    for i, p in enumerate(points):
        if all(float(np.linalg.norm(p - points[j])) >= spacing for j in kept):
            kept.append(i)
            if len(kept) == limit:
                break
    return kept
