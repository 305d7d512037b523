"""Where a whole trial's time goes: cProfile over full trials, bucketed by kind of work.

Runs ``--trials`` trials of each suite in this process (after one warm-up trial, so imports and
caches are not counted), profiles them with cProfile and sums each function's own time into
buckets: physics (``mj_step``), depth capture (rendering or ray casting and the noise model),
point processing (self-filter, filters, transforms, voxels, RANSAC, clustering, free space),
planning (IK, RRT, collision checks), scene generation (MjSpec, compiling, settling is physics),
and the rest (Python bookkeeping of the simulation loop, the judge, rows). Prints one JSON line.
The numeric libraries run one thread each, as in a trial's own process (``runner/threads.py``):
with a BLAS thread per core and two trials running beside it, cProfile charged the point
transforms 7x their cost (1.96 s against 0.28 s over 3 ``basic`` trials).

Usage: MUJOCO_GL=egl python benchmarks/profile_trials.py [--trials 3] [--suites basic,clutter]
       [--depth auto|render|raycast]
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import time

os.environ.setdefault("MUJOCO_GL", "egl")

from placebench.runner.threads import single_thread_environment  # before NumPy loads

single_thread_environment()  # one BLAS thread, as in a trial's own process

from placebench.config import load_suite  # noqa: E402
from placebench.pipeline.algorithms import Algorithms  # noqa: E402
from placebench.runner.trial import run_trial  # noqa: E402
from placebench.runner.trial_spec import TrialSpec  # noqa: E402

#: Buckets, tried in order: a function's own time goes to the first whose pattern its name holds.
BUCKETS = (
    ("physics", ("mj_step",)),
    (
        "depth capture",
        (
            "mj_multiRay",
            "mjr_",
            "kinect_noise",
            "depth_render",
            "depth_kernels",
            "kinect.py",
            "renderer.py",
            "gl_context",
        ),
    ),
    (
        "point processing",
        (
            "self_filter",
            "point_cloud",
            "voxel_kernel",
            "point_select",
            "pose.py:122",
            "views.py",
            "ransac",
            "clustering",
            "free_space",
            "multiview",
            "object_model",
            "hull",
            "surface.py",
            "qhull",
            "cKDTree",
        ),
    ),
    (
        "planning",
        ("rrt", "/ik.py", "mink", "planning_world", "mj_collision", "mj_fwdPosition", "mj_kinematics"),
    ),
    (
        "scene generation",
        ("scene_builder", "_specs", "compile", "furniture", "clutter_layout", "grasp_sampler"),
    ),
)


def bucket(name: str) -> str:
    for label, patterns in BUCKETS:
        if any(p in name for p in patterns):
            return label
    return "other"


def _library(file: str) -> bool:
    """Built-ins and NumPy/SciPy internals: their time belongs to whoever called them."""
    return file == "~" or "site-packages/numpy" in file or "site-packages/scipy" in file


def attribute(stats: dict[tuple[str, int, str], tuple]) -> dict[str, float]:
    """Each function's own time summed per bucket; a library function's own time is split over
    its callers (by the time spent in it from each) and charged to their buckets, recursively."""
    sums: dict[str, float] = {}

    def charge(func: tuple[str, int, str], seconds: float, depth: int) -> None:
        file, line, name = func
        label = bucket(f"{file}:{line}({name})")
        callers = stats[func][4] if func in stats else {}
        if label == "other" and _library(file) and callers and depth < 8:
            total = sum(c[2] for c in callers.values()) or 1.0
            for caller, c in callers.items():
                charge(caller, seconds * c[2] / total, depth + 1)
            return
        sums[label] = sums.get(label, 0.0) + seconds

    for func, (_, _, tottime, _, _) in stats.items():
        charge(func, tottime, 0)
    return sums


def profile_suite(suite: str, trials: int, depth: str | None) -> dict[str, object]:
    overrides = [f"sensors.depth={depth}"] if depth else []
    cfg = load_suite(suite, overrides)
    run_trial(TrialSpec(cfg, trials, 0, Algorithms()))  # warm-up, not counted
    profiler = cProfile.Profile()
    wall0 = time.perf_counter()
    sim = 0.0
    profiler.enable()
    for t in range(trials):
        sim += float(run_trial(TrialSpec(cfg, t, 0, Algorithms())).row.get("sim_total") or 0.0)
    profiler.disable()
    wall = time.perf_counter() - wall0
    sums = attribute(pstats.Stats(profiler).stats)  # type: ignore[attr-defined]
    total = sum(sums.values())
    return {
        "trials": trials,
        "wall_s_per_trial": round(wall / trials, 2),
        "sim_s_per_trial": round(sim / trials, 1),
        "share": {k: round(v / total, 3) for k, v in sorted(sums.items(), key=lambda kv: -kv[1])},
        "seconds_per_trial": {
            k: round(v / trials, 2) for k, v in sorted(sums.items(), key=lambda kv: -kv[1])
        },
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=3)
    parser.add_argument("--suites", default="basic,clutter")
    parser.add_argument("--depth", default=None, help="sensors.depth (default: the suite's)")
    args = parser.parse_args()
    out = {"benchmark": "profile_trials", "depth": args.depth or "suite default"}
    for suite in args.suites.split(","):
        out[suite] = profile_suite(suite, args.trials, args.depth)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
