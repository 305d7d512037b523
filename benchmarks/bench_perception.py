"""Perception timings and Module 1 model quality.

1. Time per 640 x 480 depth capture by ray casting (noise on and off) against MuJoCo's OpenGL depth
   render of the same view in the same process (the peer; needs ``MUJOCO_GL``, e.g. egl).
2. Time per full 9-view scan of the held object (simulated arm and head motion included).
3. Model quality over the named library (one trial per object in the ``basic`` table scene):
   coverage, Chamfer distance and contamination per object, and the mean per class, against the
   targets for simple objects (coverage >= 80 %, Chamfer <= 5 mm).

Usage: MUJOCO_GL=egl python benchmarks/bench_perception.py [--repeats 5] [--objects all|none|a,b]
Prints one JSON line as its last line.
"""

from __future__ import annotations

import argparse
import json
import os
import time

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
from placebench.perception.object_model import ObjectModelError
from placebench.robot.kinect import DepthCamera, render_depth
from placebench.robot.kinect_noise import KinectNoise
from placebench.scene.object_definition import named_objects
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import START_KEYFRAME


def best_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def scan_object(name: str, trial: int = 0) -> dict[str, float | str]:
    t = time.perf_counter()
    try:
        done = scan_held_object(name, trial, np.random.default_rng(trial))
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
        "coverage": round(metrics.coverage, 4),
        "chamfer_mm": round(metrics.chamfer * 1000, 3),
        "contamination": round(metrics.contamination, 5),
        "scan_wall_s": round(wall, 2),
        "scan_sim_s": round(result.duration, 2),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--objects", default="all", help="'all', 'none' or a comma-separated list")
    args = parser.parse_args()

    scene = generate_scene(load_suite("clutter"), 4)
    model = scene.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(START_KEYFRAME).id)
    mujoco.mj_forward(model, data)
    rng = np.random.default_rng(0)
    noisy = DepthCamera(model)
    perfect = DepthCamera(model, noise=KinectNoise(enabled=False))
    t_noisy = best_time(lambda: noisy.capture(data, rng), args.repeats)
    t_perfect = best_time(lambda: perfect.capture(data, rng), args.repeats)
    renderer = mujoco.Renderer(model, 480, 640)
    renderer.enable_depth_rendering()

    def render() -> None:
        renderer.update_scene(data, camera=noisy.camera_id)
        renderer.render()

    render()  # context creation is not part of a capture
    t_render = best_time(render, args.repeats)
    rendered = render_depth(model, data, perfect)
    frame = perfect.capture(data, rng)
    both = frame.valid & (rendered > 0) & (rendered < 3.0)
    agreement = float(np.median(np.abs(frame.depth - rendered)[both]))

    names = (
        []
        if args.objects == "none"
        else (sorted(named_objects()) if args.objects == "all" else args.objects.split(","))
    )
    rows = [scan_object(n) for n in names]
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
    scan_times = [x["scan_wall_s"] for x in ok]
    result = {
        "benchmark": "perception",
        "capture_640x480_noisy_s": round(t_noisy, 4),
        "capture_640x480_perfect_s": round(t_perfect, 4),
        "mujoco_depth_render_640x480_s": round(t_render, 4),
        "ratio_noisy_capture_vs_render": round(t_noisy / t_render, 2),
        "ratio_perfect_capture_vs_render": round(t_perfect / t_render, 2),
        "median_abs_depth_difference_vs_render_m": agreement,
        "scan_9_views_median_wall_s": round(float(np.median(scan_times)), 2) if scan_times else None,
        "targets": {"coverage_min": COVERAGE_TARGET, "chamfer_max_mm": CHAMFER_TARGET * 1000},
        "by_class": by_class,
        "objects": rows,
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
