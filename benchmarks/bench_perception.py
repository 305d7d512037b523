"""Perception timings and Module 1 model quality, for both depth backends side by side.

1. Time per 640 x 480 noisy depth capture with the ``render`` backend (MuJoCo's OpenGL renderer,
   needs ``MUJOCO_GL``, e.g. egl) against the ``raycast`` backend (the peer) in the same process,
   noise on and off, the two backends' captures taking turns (best of ``--repeats`` each), and
   the two backends' agreement (median depth difference away from depth edges; goal < 0.5 mm;
   capture goal: render >= 10x faster).
2. Time per full 9-view scan of the held object (simulated arm and head motion included).
3. Model quality over the named library (one trial per object in the ``basic`` table scene), per
   backend: coverage, Chamfer distance and contamination per object, and the mean per class,
   against the targets for simple objects (coverage >= 80 %, Chamfer <= 5 mm); the render backend
   must stay within 1 point and 0.3 mm of the ray cast.

Usage: MUJOCO_GL=egl python benchmarks/bench_perception.py [--repeats 5] [--objects all|none|a,b]
       [--backends raycast,render] [--clearance 0.005] [--scan-speed 0.3]
Prints one JSON line as its last line.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections.abc import Callable
from typing import TypeVar

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np

from placebench.config import load_suite
from placebench.evaluation.held_object_scan import scan_held_object
from placebench.evaluation.object_model_metrics import (
    CHAMFER_TARGET,
    COVERAGE_TARGET,
    object_model_metrics,
)
from placebench.perception.multiview import MultiviewConfig
from placebench.perception.object_model import ObjectModelError
from placebench.robot.depth_render import DepthBackend
from placebench.robot.kinect import DepthCamera
from placebench.robot.kinect_noise import KinectNoise
from placebench.scene.object_definition import named_objects
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import START_KEYFRAME

K = TypeVar("K")


def interleaved_best_times(work: dict[K, Callable[[], object]], repeats: int) -> dict[K, float]:
    """Each callable's best wall time over ``repeats`` rounds, the callables taking turns."""
    times: dict[K, list[float]] = {key: [] for key in work}
    for _ in range(repeats):
        for key, fn in work.items():
            t = time.perf_counter()
            fn()
            times[key].append(time.perf_counter() - t)
    return {key: min(v) for key, v in times.items()}


def scan_object(
    name: str, backend: DepthBackend, trial: int = 0, config: MultiviewConfig | None = None
) -> dict[str, float | str]:
    t = time.perf_counter()
    try:
        done = scan_held_object(name, trial, np.random.default_rng(trial), config=config, depth=backend)
    except ObjectModelError as exc:
        cls = named_objects()[name].object_class.value
        return {"object": name, "class": cls, "error": str(exc)}
    wall = time.perf_counter() - t
    result = done.result
    metrics = object_model_metrics(
        result.model.points,
        done.point_labels,
        done.scene.held.mesh,
        done.object_in_tool,
        done.object_geoms,
    )
    return {
        "object": name,
        "class": done.scene.truth.object_class.value,
        "views": result.model.views,
        "skipped_views": list(result.skipped_views),
        "coverage": round(metrics.coverage, 4),
        "chamfer_mm": round(metrics.chamfer * 1000, 3),
        "contamination": round(metrics.contamination, 5),
        "scan_wall_s": round(wall, 2),
        "scan_sim_s": round(result.duration, 2),
    }


def _away_from_edges(depth: np.ndarray, pixels: int = 2) -> np.ndarray:
    """Pixels at least ``pixels`` away from a depth jump of more than 2 % (or a missing return)."""
    from scipy import ndimage

    jump = np.zeros(depth.shape, dtype=bool)
    for axis in (0, 1):
        a = np.take(depth, range(1, depth.shape[axis]), axis=axis)
        b = np.take(depth, range(depth.shape[axis] - 1), axis=axis)
        edge = np.abs(a - b) > 0.02 * np.maximum(np.minimum(a, b), 1e-6)
        for pad in ((1, 0), (0, 1)):
            width = [(0, 0), (0, 0)]
            width[axis] = pad
            jump |= np.pad(edge, width)
    return ~ndimage.binary_dilation(jump, iterations=pixels)


def _fidelity(rows: list[dict[str, float | str]]) -> dict[str, object]:
    ok = [r for r in rows if "error" not in r]
    by_class = {}
    for cls in ("simple", "complex"):
        r = [x for x in ok if x["class"] == cls]
        if r:
            by_class[cls] = {
                "objects": len([x for x in rows if x["class"] == cls]),
                "modelled": len(r),
                "mean_coverage": round(float(np.mean([x["coverage"] for x in r])), 4),
                "min_coverage": round(float(np.min([x["coverage"] for x in r])), 4),
                "mean_chamfer_mm": round(float(np.mean([x["chamfer_mm"] for x in r])), 3),
                "max_chamfer_mm": round(float(np.max([x["chamfer_mm"] for x in r])), 3),
                "max_contamination": float(np.max([x["contamination"] for x in r])),
            }
    scan_times = [float(x["scan_wall_s"]) for x in ok]
    return {
        "scan_9_views_median_wall_s": round(float(np.median(scan_times)), 2) if scan_times else None,
        "by_class": by_class,
        "objects": rows,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--objects", default="all", help="'all', 'none' or a comma-separated list")
    parser.add_argument("--backends", default="raycast,render", help="depth backends for the scans")
    parser.add_argument(
        "--clearance",
        type=float,
        default=MultiviewConfig().clearance,
        help="the scan's clearance check, metres (0: every view, as before the check)",
    )
    parser.add_argument(
        "--scan-speed",
        type=float,
        default=MultiviewConfig().speed_scale,
        help="fraction of the arm's joint velocity limits used between the scan's views",
    )
    args = parser.parse_args()

    scene = generate_scene(load_suite("clutter"), 4)
    model = scene.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(START_KEYFRAME).id)
    mujoco.mj_forward(model, data)
    captures: dict[str, float] = {}
    frames = {}
    for noise in (True, False):
        cams = {
            backend: DepthCamera(model, noise=KinectNoise(enabled=noise), backend=backend)
            for backend in (DepthBackend.RAYCAST, DepthBackend.RENDER)
        }
        for cam in cams.values():
            cam.capture(data, np.random.default_rng(0))  # the renderer's context is made once
        # The two backends alternate, capture by capture, so that a machine whose speed drifts
        # (a shared host) slows both alike; each backend's best time is kept.
        best = interleaved_best_times(
            {b: (lambda cam=cam: cam.capture(data, np.random.default_rng(0))) for b, cam in cams.items()},
            args.repeats,
        )
        for backend, cam in cams.items():
            captures[f"{backend.value}_{'noisy' if noise else 'perfect'}"] = best[backend]
            frames[(backend, noise)] = cam.capture(data, np.random.default_rng(0))
    agreement = {}
    for noise in (False, True):
        cast, drawn = frames[(DepthBackend.RAYCAST, noise)], frames[(DepthBackend.RENDER, noise)]
        inside = _away_from_edges(frames[(DepthBackend.RAYCAST, False)].depth)
        both = cast.valid & drawn.valid & inside
        agreement["noisy" if noise else "perfect"] = float(np.median(np.abs(cast.depth - drawn.depth)[both]))

    names = (
        []
        if args.objects == "none"
        else (sorted(named_objects()) if args.objects == "all" else args.objects.split(","))
    )
    backends = [DepthBackend.parse(b) for b in args.backends.split(",")]
    config = MultiviewConfig(clearance=args.clearance, speed_scale=args.scan_speed)
    fidelity = {b.value: _fidelity([scan_object(n, b, 0, config) for n in names]) for b in backends}

    result = {
        "benchmark": "perception",
        "capture_640x480_s": {k: round(v, 4) for k, v in captures.items()},
        "ratio_noisy_raycast_vs_render": round(captures["raycast_noisy"] / captures["render_noisy"], 2),
        "ratio_perfect_raycast_vs_render": round(captures["raycast_perfect"] / captures["render_perfect"], 2),
        "median_abs_depth_difference_away_from_edges_m": agreement,
        "targets": {"coverage_min": COVERAGE_TARGET, "chamfer_max_mm": CHAMFER_TARGET * 1000},
        "scan_clearance_m": args.clearance,
        "scan_speed_scale": args.scan_speed,
        "fidelity": fidelity,
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
