"""Euclidean clustering (PCL's EuclideanClusterExtraction) with a KD-tree."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from placebench.geometry.errors import DegenerateGeometryError, as_points


def euclidean_clusters(
    points: ArrayLike, tolerance: float, min_size: int = 1, max_size: int | None = None
) -> list[NDArray[np.int_]]:
    """Splits points into clusters whose members chain within ``tolerance`` of each other.

    Args:
        points: Points, shape (N, 3).
        tolerance: Largest gap inside a cluster, metres.
        min_size: Smallest cluster kept.
        max_size: Largest cluster kept (None: no limit).

    Returns:
        Index arrays of the clusters, largest first.
    """
    pts = as_points(points, minimum=0)
    if tolerance <= 0:
        raise DegenerateGeometryError(f"cluster tolerance must be > 0, got {tolerance}")
    if len(pts) == 0:
        return []
    pairs = cKDTree(pts).query_pairs(r=tolerance, output_type="ndarray")
    n = len(pts)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    clusters = [np.flatnonzero(labels == k) for k in np.unique(labels)]
    clusters = [c for c in clusters if len(c) >= min_size and (max_size is None or len(c) <= max_size)]
    clusters.sort(key=len, reverse=True)
    return clusters
