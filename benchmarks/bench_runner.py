"""Throughput of ``placebench run`` with 1 and 2 workers, and where a trial's time goes.

For each suite (``basic``, ``clutter``) the same first N trials run with 1 worker, then with 2
(each trial in its own process, as ``placebench run`` does), and the wall time of each run gives
trials per minute; the ratio of the two is the parallel speed-up (goal >= 1.8 with 2 workers).
From the 1-worker rows, each stage's share of a trial's wall time; the peer figure is the share
that raw physics stepping would take: the trial's simulated duration stepped with one
``mujoco.mj_step(model, data, nstep=N)`` call on the trial's own model, timed in this process.
Prints one JSON line as its last line.

Usage: python benchmarks/bench_runner.py [--trials 4] [--suites basic,clutter]
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from placebench.config import load_suite
from placebench.runner.suite_runner import RunOptions, run_suite
from placebench.scene.scene_builder import START_KEYFRAME, generate_scene

STAGES = ("scene", "prepare", "model_object", "stable_pose", "find_surface", "approach", "place")


def raw_physics_seconds(suite: str, trial: int, sim_seconds: float) -> float:
    """Wall seconds of one ``mj_step`` call covering ``sim_seconds`` on the trial's model."""
    scene = generate_scene(load_suite(suite), trial)
    data = mujoco.MjData(scene.model)
    mujoco.mj_resetDataKeyframe(scene.model, data, scene.model.key(START_KEYFRAME).id)
    steps = int(sim_seconds / scene.model.opt.timestep)
    t = time.perf_counter()
    mujoco.mj_step(scene.model, data, nstep=max(steps, 1))
    return time.perf_counter() - t


def bench_suite(suite: str, trials: int) -> dict[str, Any]:
    out: dict[str, Any] = {}
    tables = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            result = run_suite(RunOptions(suite, Path(tmp) / "run", trials=trials, workers=workers))
            wall = time.perf_counter() - t
        tables[workers] = result.table
        out[f"trials_per_min_{workers}w"] = round(60.0 * trials / wall, 2)
    out["speedup_2w"] = round(out["trials_per_min_2w"] / out["trials_per_min_1w"], 3)
    table = tables[1]
    total = float(table["time_total"].sum())
    out["trial_wall_s_mean"] = round(total / len(table), 2)
    out["trials_per_hour_2_cores"] = round(60.0 * out["trials_per_min_2w"])
    out["stage_share"] = {
        s: round(float(table[f"time_{s}"].fillna(0).sum()) / total, 3) for s in STAGES if f"time_{s}" in table
    }
    raw = sum(raw_physics_seconds(suite, int(r.trial), float(r.sim_total)) for r in table.itertuples())
    out["raw_physics_share"] = round(raw / total, 3)
    out["sim_s_per_trial_mean"] = round(float(table["sim_total"].mean()), 1)
    out["placing_rate"] = round(float(table["placing"].fillna(False).astype(bool).mean()), 3)
    out["identical_1w_2w"] = bool(
        np.array_equal(
            tables[1].sort_values("trial")["outcome"].to_numpy(), tables[2].sort_values("trial")["outcome"].to_numpy()
        )
    )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=4, help="trials per suite and worker count")
    parser.add_argument("--suites", default="basic,clutter")
    args = parser.parse_args()
    figures: dict[str, Any] = {
        "benchmark": "runner",
        "trials": args.trials,
        "machine": platform.machine(),
        "mujoco": mujoco.__version__,
    }
    for suite in args.suites.split(","):
        figures[suite] = bench_suite(suite, args.trials)
        print(f"{suite}: {figures[suite]}", flush=True)
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
