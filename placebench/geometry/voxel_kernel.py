"""The voxel grid's representative points, compiled (Numba): one hash-table pass, no sort.

:func:`~placebench.geometry.point_cloud.voxel_downsample_indices` keeps, per occupied voxel, the
point nearest the voxel's mean. Grouping the points with ``np.unique`` sorts all of them (13-18 ms
for a 640 x 480 view's 120,000 points on this project's machines, and the pipeline downsamples
about 40 clouds a trial); :func:`nearest_to_voxel_means` groups them in a hash table keyed by the
voxel's cell, in the points' order, in 3-5 ms. The answer is the same bit for bit: each voxel's
sum accumulates its points in input order (as ``np.bincount`` does), the mean is that sum over
the count, the distance is ``sqrt((dx^2 + dy^2) + dz^2)`` (the order ``np.linalg.norm`` adds a
row of three in), and of equally near points the first wins (:mod:`placebench.compiled`).
The cloud's extent (which decides whether one int64 key per cell fits) is found in the kernel
too: NumPy's ``min(axis=0)`` and ``max(axis=0)`` over an (N, 3) cloud are strided reductions
that took 4 ms each on a 150,000-point view, more than the hash table itself.
``tests/test_geometry_tools.py`` compares it with the NumPy form.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from placebench.compiled import kernel

#: Fibonacci hashing's multiplier (2**64 over the golden ratio).
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


@kernel("int64[::1](float64[:, ::1], float64)")
def nearest_to_voxel_means(
    points: NDArray[np.float64], voxel: float
) -> NDArray[np.int64]:  # pragma: no cover
    """Sorted indices of the point nearest its voxel's mean, one per occupied voxel.

    Args:
        points: Finite points, shape (N, 3), N >= 1, metres.
        voxel: Voxel edge, metres (> 0).

    Returns:
        Shape (M,), ascending; empty (M = 0) where the box of occupied cells holds 2**62 cells or
        more, too many for one int64 key per cell (the caller then takes the NumPy form).
    """
    n = points.shape[0]
    lo0 = hi0 = points[0, 0]
    lo1 = hi1 = points[0, 1]
    lo2 = hi2 = points[0, 2]
    for i in range(1, n):  # the extent in one pass (NumPy's min(axis=0) took as long as all this)
        x, y, z = points[i, 0], points[i, 1], points[i, 2]
        lo0, hi0 = x if x < lo0 else lo0, x if x > hi0 else hi0
        lo1, hi1 = y if y < lo1 else lo1, y if y > hi1 else hi1
        lo2, hi2 = z if z < lo2 else lo2, z if z > hi2 else hi2
    # The lowest and highest cells (floor and a division by voxel > 0 keep the order), and the
    # extent test as NumPy's np.prod of three multiplies them: left to right.
    c0, c1, c2 = np.floor(lo0 / voxel), np.floor(lo1 / voxel), np.floor(lo2 / voxel)
    e0 = np.floor(hi0 / voxel) - c0 + 1.0
    e1 = np.floor(hi1 / voxel) - c1 + 1.0
    e2 = np.floor(hi2 / voxel) - c2 + 1.0
    if (e0 * e1) * e2 >= 2.0**62:
        return np.empty(0, dtype=np.int64)
    cells = np.empty((n, 3), dtype=np.int64)
    for i in range(n):
        for k in range(3):
            cells[i, k] = np.int64(np.floor(points[i, k] / voxel))
    k0, k1, k2 = np.int64(c0), np.int64(c1), np.int64(c2)
    d1 = np.int64(np.floor(hi1 / voxel)) - k1 + 1
    d2 = np.int64(np.floor(hi2 / voxel)) - k2 + 1
    bits = 1
    while (1 << bits) < 2 * n:
        bits += 1
    mask = (1 << bits) - 1
    shift = np.uint64(64 - bits)
    table = np.full(1 << bits, -1, dtype=np.int64)  # the cell's key, -1: empty
    slot_voxel = np.empty(1 << bits, dtype=np.int64)
    voxel_of = np.empty(n, dtype=np.int64)
    count = 0
    last_key, last_voxel = np.int64(-1), np.int64(-1)
    for i in range(n):
        key = ((cells[i, 0] - k0) * d1 + (cells[i, 1] - k1)) * d2 + (cells[i, 2] - k2)
        if key != last_key:  # neighbouring pixels share a voxel: skip the probe
            h = np.int64((np.uint64(key) * _GOLDEN) >> shift) & mask
            while table[h] != -1 and table[h] != key:
                h = (h + 1) & mask
            if table[h] == -1:
                table[h] = key
                slot_voxel[h] = count
                count += 1
            last_key, last_voxel = key, slot_voxel[h]
        voxel_of[i] = last_voxel
    means = np.zeros((count, 3))
    counts = np.zeros(count, dtype=np.int64)
    for i in range(n):
        v = voxel_of[i]
        counts[v] += 1
        for k in range(3):
            means[v, k] += points[i, k]
    for v in range(count):
        c = np.float64(counts[v])
        for k in range(3):
            means[v, k] = means[v, k] / c
    nearest = np.full(count, np.inf)
    chosen = np.empty(count, dtype=np.int64)
    for i in range(n):
        v = voxel_of[i]
        dx = points[i, 0] - means[v, 0]
        dy = points[i, 1] - means[v, 1]
        dz = points[i, 2] - means[v, 2]
        d = np.sqrt((dx * dx + dy * dy) + dz * dz)
        if d < nearest[v]:
            nearest[v] = d
            chosen[v] = i
    keep = np.zeros(n, dtype=np.bool_)
    for v in range(count):
        keep[chosen[v]] = True
    return np.flatnonzero(keep)
