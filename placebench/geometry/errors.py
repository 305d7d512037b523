"""Errors of the point-cloud and geometry tools."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.exceptions import PlacebenchError


class DegenerateGeometryError(PlacebenchError, ValueError):
    """Input geometry is empty, too small, non-finite, collinear or coplanar for the operation."""


def as_points(points: ArrayLike, dim: int = 3, minimum: int = 1, what: str = "points") -> NDArray[np.float64]:
    """Validates a point array.

    Args:
        points: Array-like of shape (N, dim).
        dim: Required dimension (2 or 3).
        minimum: Smallest allowed N.
        what: Name used in error messages.

    Returns:
        The points as a float array of shape (N, dim).

    Raises:
        DegenerateGeometryError: If the shape is wrong, there are too few points, or any
            coordinate is NaN or infinite.
    """
    arr = np.asarray(points, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != dim:
        if arr.size == 0:
            arr = arr.reshape(0, dim)
        else:
            raise DegenerateGeometryError(f"{what} must have shape (N, {dim}), got {arr.shape}")
    if len(arr) < minimum:
        raise DegenerateGeometryError(f"{what}: need at least {minimum} points, got {len(arr)}")
    if not np.isfinite(arr).all():
        raise DegenerateGeometryError(f"{what}: coordinates must be finite (found NaN or Inf)")
    return arr
