"""Throughput of ``placebench run`` with 1 and 2 workers, and where a trial's time goes.

For each suite (``basic``, ``clutter``) and each depth backend (``raycast``, the peer, and
``render``; ``--depths``), the same first N trials run with 1 worker, then with 2 (each trial in
its own process, as ``placebench run`` does), and the wall time of each run gives trials per
minute and per hour (goal: >= 3,000 an hour on 2 cores); the ratio of the two is the parallel
speed-up (goal >= 1.8 with 2 workers). From the 1-worker rows: each stage's share of a trial's
wall time; wall seconds per simulated second; the ratio of a trial's wall time to raw physics
stepping (goal <= 1.7), raw stepping being the trial's simulated duration stepped with one
``mujoco.mj_step(model, data, nstep=N)`` call on the trial's own model, timed in this process;
and the trial processes' peak resident memory (goal < 1.5 GiB). The same two figures from CPU
seconds (``cpu_total``, each trial process's user and system time, and this process's for the raw
step) say what a trial costs whatever else the host runs: ``trials_per_hour_2_cores_from_cpu`` is
two cores' 7,200 CPU seconds an hour over a trial's CPU seconds, so it leaves out the runner's own
work and any loss to parallel running.
With Ray installed (``pip install 'placebench[ray]'``), the same trials also run on a local Ray
instance with 2 CPUs, and ``ray_vs_local_2w`` is its throughput over the local pool's (goal: within
10 %). One untimed trial runs first (the fork server's start and imports are not a trial's).
Prints one JSON line as its last line.

Usage: MUJOCO_GL=egl python benchmarks/bench_runner.py [--trials 4] [--suites basic,clutter]
       [--depths raycast,render] [--no-ray]
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pandas as pd

from placebench.config import load_suite
from placebench.evaluation.trial_row import STAGE_TIME_COLUMNS
from placebench.runner.suite_runner import RunOptions, run_suite
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import START_KEYFRAME

STAGES = STAGE_TIME_COLUMNS[:-1]  # without "total"


def raw_physics_seconds(suite: str, trial: int, sim_seconds: float) -> tuple[float, float]:
    """Wall and CPU seconds of one ``mj_step`` call covering ``sim_seconds`` on the trial's model."""
    scene = generate_scene(load_suite(suite), trial)
    data = mujoco.MjData(scene.model)
    mujoco.mj_resetDataKeyframe(scene.model, data, scene.model.key(START_KEYFRAME).id)
    steps = int(sim_seconds / scene.model.opt.timestep)
    t, c = time.perf_counter(), time.process_time()
    mujoco.mj_step(scene.model, data, nstep=max(steps, 1))
    return time.perf_counter() - t, time.process_time() - c


def _timed_run(options: RunOptions) -> tuple[float, Any]:
    t = time.perf_counter()
    result = run_suite(options)
    return time.perf_counter() - t, result.table


def bench_suite(suite: str, trials: int, ray: bool, depth: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    tables = {}
    sets = (f"sensors.depth={depth}",)
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            wall, tables[workers] = _timed_run(
                RunOptions(suite, Path(tmp) / "run", trials=trials, workers=workers, overrides=sets)
            )
        out[f"trials_per_min_{workers}w"] = round(60.0 * trials / wall, 2)
    out["speedup_2w"] = round(out["trials_per_min_2w"] / out["trials_per_min_1w"], 3)
    if ray:
        from placebench.runner.executor import ExecutorKind

        with tempfile.TemporaryDirectory() as tmp:
            options = RunOptions(
                suite, Path(tmp) / "run", trials=trials, workers=2, executor=ExecutorKind.RAY, overrides=sets
            )
            wall, ray_table = _timed_run(options)
        out["trials_per_min_ray_2cpu"] = round(60.0 * trials / wall, 2)
        out["ray_vs_local_2w"] = round(out["trials_per_min_ray_2cpu"] / out["trials_per_min_2w"], 3)
        out["identical_ray_local"] = bool(
            np.array_equal(
                ray_table.sort_values("trial")["outcome"].to_numpy(),
                tables[2].sort_values("trial")["outcome"].to_numpy(),
            )
        )
    table = tables[1]
    total = float(table["time_total"].sum())
    out["trial_wall_s_mean"] = round(total / len(table), 2)
    out["trials_per_hour_2_cores"] = round(60.0 * out["trials_per_min_2w"])
    out["stage_share"] = {
        s: round(float(table[f"time_{s}"].fillna(0).sum()) / total, 3) for s in STAGES if f"time_{s}" in table
    }
    raws = [raw_physics_seconds(suite, int(r.trial), float(r.sim_total)) for r in table.itertuples()]
    raw, raw_cpu = sum(w for w, _ in raws), sum(c for _, c in raws)
    out["raw_physics_share"] = round(raw / total, 3)
    out["wall_vs_raw_mj_step"] = round(total / raw, 2)
    # The same from CPU seconds (the trial processes' own, and this process's for the raw step):
    # what a trial costs, whatever else the host runs; 2 cores doing nothing else give 7,200 s.
    cpu = float(table["cpu_total"].sum())
    out["trial_cpu_s_mean"] = round(cpu / len(table), 2)
    out["trials_per_hour_2_cores_from_cpu"] = round(7200.0 * len(table) / cpu)
    out["cpu_vs_raw_mj_step_cpu"] = round(cpu / raw_cpu, 2)
    out["sim_s_per_trial_mean"] = round(float(table["sim_total"].mean()), 1)
    out["wall_s_per_sim_s"] = round(total / float(table["sim_total"].sum()), 3)
    both = pd.concat([tables[1], tables[2]])
    out["memory_peak_mb_max"] = float(both["memory_peak_mb"].max())
    out["memory_peak_mb_median"] = float(both["memory_peak_mb"].median())
    out["depth_backend"] = sorted(set(both["depth_backend"].dropna()))
    out["placing_rate"] = round(float(table["placing"].fillna(False).astype(bool).mean()), 3)
    out["identical_1w_2w"] = bool(
        np.array_equal(
            tables[1].sort_values("trial")["outcome"].to_numpy(),
            tables[2].sort_values("trial")["outcome"].to_numpy(),
        )
    )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=4, help="trials per suite and worker count")
    parser.add_argument("--suites", default="basic,clutter")
    parser.add_argument("--depths", default="raycast,render", help="depth backends, the peer first")
    parser.add_argument("--no-ray", action="store_true", help="skip the Ray executor")
    args = parser.parse_args()
    import importlib.util

    ray = not args.no_ray and importlib.util.find_spec("ray") is not None
    if ray:
        import ray as ray_module

        # One local instance for every suite, started before timing (its start-up is not a trial's).
        ray_module.init(num_cpus=2, log_to_driver=False, include_dashboard=False)
    # The fork server, its imports and the first scene's caches, before timing: otherwise the
    # first 1-worker run pays them (a 2-worker speed-up of 2.3 on 6 trials).
    with tempfile.TemporaryDirectory() as tmp:
        run_suite(RunOptions(args.suites.split(",")[0], Path(tmp) / "warm", trials=1, workers=1))
    figures: dict[str, Any] = {
        "benchmark": "runner",
        "trials": args.trials,
        "machine": platform.machine(),
        "mujoco": mujoco.__version__,
    }
    depths = args.depths.split(",")
    for suite in args.suites.split(","):
        figures[suite] = {d: bench_suite(suite, args.trials, ray, d) for d in depths}
        if len(depths) > 1:
            peer, new = figures[suite][depths[0]], figures[suite][depths[-1]]
            figures[suite][f"{depths[-1]}_vs_{depths[0]}_throughput_2w"] = round(
                new["trials_per_min_2w"] / peer["trials_per_min_2w"], 3
            )
        print(f"{suite}: {figures[suite]}", file=sys.stderr, flush=True)
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
