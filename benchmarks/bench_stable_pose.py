"""Stable-pose algorithms on the same scanned clouds, against trimesh's compute_stable_poses.

Every named object is scanned once (Module 1, 9 views, noise on, ``basic`` table scene); on that
same model ``thesis``, ``thesis-margin`` and ``quasi-static`` each predict, and the best pose is
judged robot-free (set down on a plane, settled with < 10 deg drift). The peer is trimesh's
``compute_stable_poses`` called directly on the model's hull with its estimated centre of mass,
in the same process. Goal: ``thesis`` at least 20x faster than trimesh while at least as
successful.

Usage: python benchmarks/bench_stable_pose.py [--repeats 5] [--objects a,b]
Prints one JSON line as its last line.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import trimesh

from placebench.evaluation.stable_pose_benchmark import scanned_input
from placebench.evaluation.stable_pose_judge import judge_resting
from placebench.evaluation.statistics import wilson
from placebench.perception.multiview import MultiviewConfig
from placebench.perception.object_model import ObjectModelError
from placebench.pipeline.catalog import STABLE_POSE
from placebench.scene.object_definition import named_objects
from placebench.scene.physical_object import named_physical

ALGOS = ("thesis", "thesis-margin", "quasi-static")


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--objects", default="")
    args = parser.parse_args()
    names = args.objects.split(",") if args.objects else sorted(named_objects())
    times: dict[str, list[float]] = {a: [] for a in (*ALGOS, "trimesh")}
    wins: dict[str, int] = dict.fromkeys(ALGOS, 0)
    trials = 0
    rng = np.random.default_rng(0)
    for name in names:
        try:
            inp = scanned_input(name, 0, MultiviewConfig())
        except ObjectModelError:
            continue
        trials += 1
        obj = named_physical(name)
        model = inp.model
        mesh = trimesh.Trimesh(model.hull.vertices, model.hull.triangles, process=True)
        com = model.com_area_weighted
        if model.hull.contains(com):
            times["trimesh"].append(
                median_time(
                    lambda m=mesh, c=com: trimesh.poses.compute_stable_poses(m, center_mass=c), args.repeats
                )
            )
        for algo_name in ALGOS:
            algo = STABLE_POSE.create(algo_name)
            times[algo_name].append(
                median_time(lambda a=algo, m=model, g=inp.gripper: a.compute(m, g), args.repeats)
            )
            poses = algo.compute(model, inp.gripper)
            if poses:
                outward = inp.object_in_tool.rotation.T @ (-poses[0].normal)
                wins[algo_name] += int(judge_resting(obj, outward, rng).success)
    med = {k: float(np.median(v)) * 1000.0 for k, v in times.items() if v}
    success = {}
    for a in ALGOS:
        r = wilson(wins[a], trials)
        success[a] = {
            "successes": r.successes,
            "trials": r.trials,
            "rate": round(r.rate, 4),
            "ci_low": round(r.ci_low, 4),
            "ci_high": round(r.ci_high, 4),
        }
    result = {
        "benchmark": "stable_pose",
        "objects_scanned": trials,
        "median_ms_per_call": {k: round(v, 3) for k, v in med.items()},
        "speedup_vs_trimesh": {a: round(med["trimesh"] / med[a], 2) for a in ALGOS if a in med},
        "success": success,
        "goal": "thesis >= 20x faster than trimesh compute_stable_poses, success >= quasi-static",
        "goal_met": bool(med["trimesh"] / med["thesis"] >= 20.0 and wins["thesis"] >= wins["quasi-static"]),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
