"""Which points of a cloud lie in an axis-aligned box or a ball, in one compiled pass (Numba).

A head view is 100,000-150,000 points, and these tests written as NumPy array expressions
(``np.all(np.abs(points - centre) <= half, axis=1)``, ``np.all((points >= lo) & (points <= hi),
axis=1)``, ``np.sum((points - centre) ** 2, axis=1) < r2``, ``np.linalg.norm(points - centre,
axis=1) > r``) make two to four (N, 3) temporaries and a reduction along the short axis: 2-8 ms
a view on this project's machines, for comparisons that cost a tenth of that. The kernels do the
same IEEE operations in the same order (a row of three adds as ``(dx^2 + dy^2) + dz^2``, the
order NumPy's sum and norm add it in), so they select the same points
(:mod:`placebench.compiled`; ``tests/test_geometry_tools.py`` holds the array expressions as the
specification).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.compiled import kernel


@kernel("boolean[::1](float64[:, ::1], float64, float64, float64, float64)")
def _within_cube(
    points: NDArray[np.float64], x: float, y: float, z: float, half: float
) -> NDArray[np.bool_]:  # pragma: no cover - compiled
    out = np.empty(points.shape[0], dtype=np.bool_)
    for i in range(points.shape[0]):
        out[i] = (
            (abs(points[i, 0] - x) <= half)
            & (abs(points[i, 1] - y) <= half)
            & (abs(points[i, 2] - z) <= half)
        )
    return out


@kernel("int64[::1](float64[:, ::1], float64[::1], float64[::1])")
def _inside_box(
    points: NDArray[np.float64], lo: NDArray[np.float64], hi: NDArray[np.float64]
) -> NDArray[np.int64]:  # pragma: no cover - compiled
    keep = np.empty(points.shape[0], dtype=np.bool_)
    for i in range(points.shape[0]):
        keep[i] = (
            (lo[0] <= points[i, 0])
            & (points[i, 0] <= hi[0])
            & (lo[1] <= points[i, 1])
            & (points[i, 1] <= hi[1])
            & (lo[2] <= points[i, 2])
            & (points[i, 2] <= hi[2])
        )
    return np.flatnonzero(keep)


@kernel("float64[::1](float64[:, ::1], float64, float64, float64)")
def _squared_distances(
    points: NDArray[np.float64], x: float, y: float, z: float
) -> NDArray[np.float64]:  # pragma: no cover - compiled
    out = np.empty(points.shape[0], dtype=np.float64)
    for i in range(points.shape[0]):
        dx, dy, dz = points[i, 0] - x, points[i, 1] - y, points[i, 2] - z
        out[i] = (dx * dx + dy * dy) + dz * dz
    return out


def _cloud(points: ArrayLike) -> NDArray[np.float64]:
    return np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))


def _coordinates(centre: ArrayLike) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in np.asarray(centre, dtype=np.float64).reshape(3))
    return x, y, z


def _squared(points: ArrayLike, centre: ArrayLike) -> NDArray[np.float64]:
    return _squared_distances(_cloud(points), *_coordinates(centre))


def within_cube(points: ArrayLike, centre: ArrayLike, half: float) -> NDArray[np.bool_]:
    """Which points lie within ``half`` of ``centre`` along every axis.

    Args:
        points: Points, shape (N, 3), metres.
        centre: The cube's centre, shape (3,), metres.
        half: Half the cube's edge, metres.

    Returns:
        Shape (N,): ``np.all(np.abs(points - centre) <= half, axis=1)``.
    """
    return _within_cube(_cloud(points), *_coordinates(centre), float(half))


def inside_box(points: ArrayLike, lo: ArrayLike, hi: ArrayLike) -> NDArray[np.int64]:
    """Indices of the points inside the box [``lo``, ``hi``] (its faces included).

    Args:
        points: Points, shape (N, 3), metres.
        lo: The box's lowest corner, shape (3,), metres.
        hi: Its highest corner, shape (3,), metres.

    Returns:
        Ascending, shape (M,): ``np.flatnonzero(np.all((points >= lo) & (points <= hi), axis=1))``.
    """
    corner = np.ascontiguousarray(np.asarray(lo, dtype=np.float64).reshape(3))
    far = np.ascontiguousarray(np.asarray(hi, dtype=np.float64).reshape(3))
    return _inside_box(_cloud(points), corner, far)


def within_ball(points: ArrayLike, centre: ArrayLike, radius: float) -> NDArray[np.int64]:
    """Indices of the points closer than ``radius`` to ``centre``.

    Args:
        points: Points, shape (N, 3), metres.
        centre: The ball's centre, shape (3,), metres.
        radius: Its radius, metres.

    Returns:
        Ascending, shape (M,): ``np.flatnonzero(np.sum((points - centre) ** 2, axis=1) <
        radius**2)``, ``radius**2`` taken as Python takes it.
    """
    return np.flatnonzero(_squared(points, centre) < float(radius) ** 2)


def beyond(points: ArrayLike, centre: ArrayLike, radius: float) -> NDArray[np.bool_]:
    """Which points lie farther than ``radius`` from ``centre``.

    Args:
        points: Points, shape (N, 3), metres.
        centre: The centre, shape (3,), metres.
        radius: The distance, metres.

    Returns:
        Shape (N,): ``np.linalg.norm(points - centre, axis=1) > radius``.
    """
    return np.sqrt(_squared(points, centre)) > float(radius)  # IEEE sqrt: rounded as in the norm
