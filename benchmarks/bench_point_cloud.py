"""Voxel-grid downsampling: :func:`voxel_downsample_indices` against its sorting peer, one process.

The peer is the previous implementation, which picked each voxel's point by sorting every point by
(voxel, distance to the voxel's mean). Both run on the same clouds (points on two planes and in a
box, 0.4 m across, on a 0.1 mm grid so that equal distances occur, like a depth image's), at three
sizes, with the scan's 3 mm voxel; their picks are checked identical. Prints one JSON line: the
median milliseconds per call of each and the speed-up per size.

    python benchmarks/bench_point_cloud.py [--repeats 7]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from placebench.geometry.point_cloud import voxel_downsample_indices

SIZES = (20_000, 100_000, 300_000)
VOXEL = 0.003


def sorting_peer(pts: np.ndarray, voxel: float) -> np.ndarray:
    """The previous implementation: one lexicographic sort of every point."""
    keys = np.floor(pts / voxel).astype(np.int64)
    keys -= keys.min(axis=0)
    dims = keys.max(axis=0) + 1
    flat = (keys[:, 0] * dims[1] + keys[:, 1]) * dims[2] + keys[:, 2]
    _, inverse, counts = np.unique(flat, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    sums = np.stack(
        [np.bincount(inverse, weights=pts[:, a], minlength=len(counts)) for a in range(3)], axis=1
    )
    dist = np.linalg.norm(pts - (sums / counts[:, None])[inverse], axis=1)
    order = np.lexsort((dist, inverse))
    first = np.ones(len(order), dtype=bool)
    first[1:] = inverse[order][1:] != inverse[order][:-1]
    return np.sort(order[first])


def cloud(n: int, rng: np.random.Generator) -> np.ndarray:
    pts = rng.uniform(-0.2, 0.2, size=(n, 3))
    pts[: n // 3, 2] = 0.0  # a table top
    pts[n // 3 : 2 * n // 3, 0] = 0.1  # a box side
    return np.round(pts, 4)


def median_ms(fn: object, pts: np.ndarray, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(pts, VOXEL)  # type: ignore[operator]
        times.append(time.perf_counter() - t0)
    return 1000.0 * statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed calls per size and implementation")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    out: dict[str, object] = {"benchmark": "point_cloud", "voxel_m": VOXEL, "sizes": list(SIZES)}
    rows = []
    for n in SIZES:
        pts = cloud(n, rng)
        identical = bool(np.array_equal(voxel_downsample_indices(pts, VOXEL), sorting_peer(pts, VOXEL)))
        ours = median_ms(voxel_downsample_indices, pts, args.repeats)
        peer = median_ms(sorting_peer, pts, args.repeats)
        rows.append(
            {
                "points": n,
                "ms": round(ours, 2),
                "peer_ms": round(peer, 2),
                "speedup": round(peer / ours, 2),
                "identical": identical,
            }
        )
    out["per_size"] = rows
    out["identical"] = all(r["identical"] for r in rows)
    print(json.dumps(out))
    return 0 if out["identical"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
