"""Convex decomposition of the real set: the scan settings against the classic ones, one process.

For every object of ``objects/real`` (as the loader hands it over) both settings decompose the
mesh without a cache, one core (``OMP_NUM_THREADS=1``). Per object and setting: wall seconds,
parts, and the volume error (union of the hulls over the mesh volume, minus one). Prints one JSON
line: the scan settings' median and max seconds, their speed-up over the classic settings, the
parts and volume errors; ``--table`` also prints a Markdown table per object.

    OMP_NUM_THREADS=1 python benchmarks/bench_decomposition.py [--table] [--scan-only]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from placebench.scene.decomposition import CLASSIC, SCAN, DecompositionSettings, compute
from placebench.scene.object_definition import real_objects
from placebench.scene.user_objects import load_user_mesh


def measure(mesh: object, settings: DecompositionSettings) -> dict[str, float]:
    t0 = time.perf_counter()
    result = compute(mesh, 0, settings)  # type: ignore[arg-type]
    seconds = time.perf_counter() - t0
    volume = float(mesh.volume)  # type: ignore[attr-defined]
    return {
        "seconds": round(seconds, 2),
        "parts": len(result.parts),
        "volume_error": round(result.volume() / volume - 1.0, 4),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", action="store_true", help="also print a Markdown table per object")
    parser.add_argument("--scan-only", action="store_true", help="skip the classic settings (minutes)")
    args = parser.parse_args()
    rows = []
    for name, definition in real_objects().items():
        mesh = load_user_mesh(definition)
        row = {"object": name, "scan": measure(mesh, SCAN)}
        if not args.scan_only:
            row["classic"] = measure(mesh, CLASSIC)
        rows.append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    scan = [r["scan"]["seconds"] for r in rows]
    out: dict[str, object] = {
        "benchmark": "decomposition",
        "objects": len(rows),
        "scan_median_s": round(statistics.median(scan), 2),
        "scan_max_s": round(max(scan), 2),
        "scan_max_parts": max(r["scan"]["parts"] for r in rows),
        "scan_max_volume_error": max(r["scan"]["volume_error"] for r in rows),
        "goal_median_s": 10.0,
        "goal_max_s": 30.0,
    }
    if not args.scan_only:
        classic = [r["classic"]["seconds"] for r in rows]
        out["classic_median_s"] = round(statistics.median(classic), 2)
        out["classic_max_s"] = round(max(classic), 2)
        out["speedup_total"] = round(sum(classic) / max(sum(scan), 1e-9), 2)
        out["classic_max_volume_error"] = max(r["classic"]["volume_error"] for r in rows)
    if args.table:
        print("| object | scan s | parts | volume error | classic s | parts | volume error |")
        print("|---|---|---|---|---|---|---|")
        for r in rows:
            s, c = r["scan"], r.get("classic", {})
            print(
                f"| {r['object']} | {s['seconds']} | {s['parts']} | {s['volume_error']:+.1%} | "
                f"{c.get('seconds', '-')} | {c.get('parts', '-')} | "
                + (f"{c['volume_error']:+.1%} |" if c else "- |")
            )
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
