"""Convex decomposition of the real set: the scan settings against a peer, in one process.

For every object of ``objects/real`` (as the loader hands it over) the scan settings and the
peer's decompose the mesh without a cache, one core (``OMP_NUM_THREADS=1``). The peer is the
classic settings (the parametric set's: minutes per object), or with ``--peer scan1`` version 1
of the scan settings (concavity 0.02 alone), or with ``--peer scan2`` version 2 (0.03, then
0.02, with no coarse try for compact solids). Per object and setting: wall seconds, parts, and the
volume error (union of the hulls over the mesh volume, minus one). Prints one JSON line: the scan
settings' median and max seconds, their speed-up over the peer, the parts and volume errors;
``--table`` also prints a Markdown table per object; ``--scan-only`` runs no peer.

    OMP_NUM_THREADS=1 python benchmarks/bench_decomposition.py [--table] [--scan-only]
        [--peer classic|scan1|scan2]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from placebench.scene.decomposition import CLASSIC, SCAN, DecompositionSettings, compute
from placebench.scene.object_definition import real_objects
from placebench.scene.user_objects import load_user_mesh

#: Version 1 of the scan settings: the concavity threshold 0.02 alone.
SCAN_V1 = replace(SCAN, name="scan", thresholds=(0.02,), solid_thresholds=())
#: Version 2: 0.03, then 0.02 while parts are left; no coarse try for compact solids.
SCAN_V2 = replace(SCAN, name="scan2", solid_thresholds=())
PEERS = {"classic": CLASSIC, "scan1": SCAN_V1, "scan2": SCAN_V2}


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
    parser.add_argument("--scan-only", action="store_true", help="run no peer")
    parser.add_argument("--peer", choices=sorted(PEERS), default="classic", help="the peer's settings")
    args = parser.parse_args()
    peer = PEERS[args.peer]
    rows = []
    for name, definition in real_objects().items():
        mesh = load_user_mesh(definition)
        row = {"object": name, "scan": measure(mesh, SCAN)}
        if not args.scan_only:
            row["peer"] = measure(mesh, peer)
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
        out["peer"] = args.peer
        peer_s = [r["peer"]["seconds"] for r in rows]
        out["peer_median_s"] = round(statistics.median(peer_s), 2)
        out["peer_max_s"] = round(max(peer_s), 2)
        out["speedup_total"] = round(sum(peer_s) / max(sum(scan), 1e-9), 2)
        out["peer_max_volume_error"] = max(r["peer"]["volume_error"] for r in rows)
    if args.table:
        print(f"| object | scan s | parts | volume error | {args.peer} s | parts | volume error |")
        print("|---|---|---|---|---|---|---|")
        for r in rows:
            s, c = r["scan"], r.get("peer", {})
            print(
                f"| {r['object']} | {s['seconds']} | {s['parts']} | {s['volume_error']:+.1%} | "
                f"{c.get('seconds', '-')} | {c.get('parts', '-')} | "
                + (f"{c['volume_error']:+.1%} |" if c else "- |")
            )
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
