"""What recording trials costs: runtime overhead and bytes per trial, and rendering a recording.

The same first N trials of each suite run with ``--record none`` (the peer: no state is sampled)
and ``--record all`` (every trial's states at 30 Hz, written as a compressed ``.npz``), 1 worker,
alternating the two twice in this process so that the machine's load falls on both alike. The
overhead is the ratio of the trials' summed wall time (``time_total``, which includes writing the
file) with and without recording (goal: under 5 %); the sizes are the files' (goal: under 1 MB for
a failed trial). Then one failed trial's recording is rendered: seconds per video frame at
640 x 480 and per report clip. Prints one JSON line as its last line.

Usage: MUJOCO_GL=egl python benchmarks/bench_recording.py [--trials 6] [--suites basic,clutter]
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

from placebench.replay.run_directory import RunDirectory, TrialId
from placebench.replay.video import VideoOptions, write_video
from placebench.runner.suite_runner import RunOptions, run_suite
from placebench.runner.trial_spec import ArtifactPolicy


def _run(suite: str, trials: int, record: ArtifactPolicy, out: Path) -> Any:
    return run_suite(RunOptions(suite, out, trials=trials, workers=1, record=record)).table


def bench_suite(suite: str, trials: int, tmp: Path) -> dict[str, Any]:
    wall = {ArtifactPolicy.NONE: 0.0, ArtifactPolicy.ALL: 0.0}
    tables = {}
    for rep in range(2):
        for policy in (ArtifactPolicy.NONE, ArtifactPolicy.ALL):
            out = tmp / f"{suite}-{policy.value}-{rep}"
            tables[policy] = _run(suite, trials, policy, out)
            wall[policy] += float(tables[policy]["time_total"].sum())
            if policy is ArtifactPolicy.ALL:
                kept = out
    recorded = tables[ArtifactPolicy.ALL]
    failed = recorded[recorded["outcome"] != "success"]
    figures: dict[str, Any] = {
        "overhead": round(wall[ArtifactPolicy.ALL] / wall[ArtifactPolicy.NONE] - 1.0, 4),
        "bytes_per_trial_mean": int(recorded["recording_bytes"].mean()),
        "bytes_per_trial_max": int(recorded["recording_bytes"].max()),
        "bytes_failed_max": int(failed["recording_bytes"].max()) if len(failed) else None,
        "sim_s_per_trial_mean": round(float(recorded["sim_total"].mean()), 1),
        "same_outcomes": bool(
            (tables[ArtifactPolicy.NONE]["outcome"].to_numpy() == recorded["outcome"].to_numpy()).all()
        ),
    }
    run = RunDirectory(kept)
    tid = TrialId(0, int(failed["trial"].iloc[0])) if len(failed) else TrialId(0, 0)
    t = time.perf_counter()
    frames = write_video(run, tid, tmp / "video.mp4", VideoOptions(speed=8.0))
    figures["video_s_per_frame_640x480"] = round((time.perf_counter() - t) / frames, 4)
    figures["video_frames"] = frames
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=6, help="trials per suite")
    parser.add_argument("--suites", default="basic,clutter")
    args = parser.parse_args()
    result: dict[str, Any] = {
        "benchmark": "recording",
        "trials": args.trials,
        "machine": platform.machine(),
        "mujoco": mujoco.__version__,
    }
    with tempfile.TemporaryDirectory() as tmp:
        for suite in args.suites.split(","):
            result[suite] = bench_suite(suite, args.trials, Path(tmp))
            print(f"{suite}: {result[suite]}", file=sys.stderr, flush=True)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
