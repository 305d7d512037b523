"""A trial's CPU seconds under two checkouts of placebench, paired trial by trial.

On a shared host the speed of a core drifts within minutes by more than a change of 10-20 %
(README, "Pipeline, runner and clutter figures": the same `bench_runner.py` run twice moved its
ratio to raw physics by 24 %), so two runs one after the other cannot tell such a change. This
runs the same trials under both checkouts in turn, trial by trial, alternating which goes first:
each checkout has a driver process of its own (started in that checkout, with it first on the
path), which runs each trial as ``placebench run`` does (``run_isolated``, in a process forked
from that checkout's fork server) and reports the trial process's CPU seconds (``cpu_total``) and
its row. The two measurements of a trial are seconds apart, so the drift cancels in their
difference.

Reports the mean paired difference of the CPU seconds, its standard error, the median, the ratio
of the sums, trials an hour two idle cores would run under each (7,200 CPU seconds over a
trial's), and whether every row is the same (the machine's measurements aside), with the trials
whose rows differ.

Usage: MUJOCO_GL=egl python benchmarks/bench_paired_cpu.py BEFORE_CHECKOUT AFTER_CHECKOUT
       [--suite clutter] [--trials 24] [--stack NAME] [--set KEY=VALUE ...]
Prints one JSON line as its last line.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np

#: The driver each checkout runs: one trial per line of stdin (its index), one JSON line out.
#: It uses only what every checkout since `cpu_total` (83c6bb7) has.
DRIVER = """
import json, sys
from placebench.config import load_suite
from placebench.pipeline.stacks import load_stack
from placebench.runner.isolation import TrialLimits, run_isolated, start_fork_server
from placebench.runner.trial_spec import TrialSpec
from placebench.evaluation.trial_row import machine_measurements

if __name__ == "__main__":
    suite, stack, overrides = sys.argv[1], sys.argv[2], sys.argv[3:]
    start_fork_server()
    cfg = load_suite(suite, overrides)
    algorithms = load_stack(stack).algorithms()
    print(json.dumps({"ready": True}), flush=True)
    for line in sys.stdin:
        trial = int(line)
        row = run_isolated(TrialSpec(cfg, trial, cfg.seed, algorithms), TrialLimits())
        cpu = row.get("cpu_total")
        drop = set(machine_measurements(row)) | {"git_revision", "placebench_version"}
        same = {k: v for k, v in row.items() if k not in drop}
        print(json.dumps({"trial": trial, "cpu": cpu, "row": same}, default=str), flush=True)
"""


class Driver:
    """One checkout's driver process.

    Args:
        checkout: The checkout's root (the directory holding its ``placebench`` package).
        argv: Suite, stack and overrides for the driver.
    """

    def __init__(self, checkout: Path, argv: list[str]) -> None:
        env = dict(os.environ, PYTHONPATH=str(checkout))
        self.checkout = checkout
        self.proc = subprocess.Popen(
            [sys.executable, "-c", DRIVER, *argv],
            cwd=checkout,
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        self._read()  # the fork server is up and its preloads are done

    def _read(self) -> dict[str, Any]:
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"the driver in {self.checkout} ended (exit status {self.proc.wait()})")
        result: dict[str, Any] = json.loads(line)
        return result

    def run(self, trial: int) -> dict[str, Any]:
        """Runs one trial; its CPU seconds and its row."""
        assert self.proc.stdin is not None
        self.proc.stdin.write(f"{trial}\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self) -> None:
        """Ends the driver."""
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait(timeout=60)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return bool(a == b)


def main() -> None:
    """Runs the paired measurement and prints its JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("before", type=Path, help="the checkout measured first (its root)")
    parser.add_argument("after", type=Path, help="the checkout compared with it")
    parser.add_argument("--suite", default="clutter")
    parser.add_argument("--trials", type=int, default=24)
    parser.add_argument("--stack", default="thesis")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    for checkout in (args.before, args.after):
        if not (checkout / "placebench" / "__init__.py").is_file():
            parser.error(f"{checkout} holds no placebench package (give a checkout's root)")
    argv = [args.suite, args.stack, *args.set]
    drivers = [Driver(args.before.resolve(), argv), Driver(args.after.resolve(), argv)]
    cpu = np.zeros((args.trials, 2))
    differing = []
    try:
        for trial in range(args.trials):
            order = (0, 1) if trial % 2 == 0 else (1, 0)  # neither always goes first
            results: dict[int, dict[str, Any]] = {}
            for k in order:
                results[k] = drivers[k].run(trial)
                cpu[trial, k] = float(results[k]["cpu"])
            a, b = results[0]["row"], results[1]["row"]
            if a.keys() != b.keys() or not all(_same(a[key], b[key]) for key in a):
                differing.append(trial)
            print(f"trial {trial}: {cpu[trial, 0]:.2f} / {cpu[trial, 1]:.2f} CPU s", file=sys.stderr)
    finally:
        for driver in drivers:
            driver.close()
    diff = cpu[:, 1] - cpu[:, 0]
    n = args.trials
    report = {
        "benchmark": "paired_cpu",
        "suite": args.suite,
        "stack": args.stack,
        "overrides": args.set,
        "trials": n,
        "before": str(args.before),
        "after": str(args.after),
        "cpu_s_mean_before": round(float(cpu[:, 0].mean()), 3),
        "cpu_s_mean_after": round(float(cpu[:, 1].mean()), 3),
        "paired_diff_s_mean": round(float(diff.mean()), 3),
        "paired_diff_s_se": round(float(diff.std(ddof=1) / math.sqrt(n)), 3) if n > 1 else None,
        "paired_diff_s_median": round(float(np.median(diff)), 3),
        "after_over_before": round(float(cpu[:, 1].sum() / cpu[:, 0].sum()), 3),
        "trials_per_hour_2_cores_from_cpu_before": round(7200.0 / float(cpu[:, 0].mean())),
        "trials_per_hour_2_cores_from_cpu_after": round(7200.0 / float(cpu[:, 1].mean())),
        "rows_identical": not differing,
        "trials_differing": differing,
    }
    print(json.dumps(report))


if __name__ == "__main__":
    main()
