"""``placebench stable-pose``: the robot-free stable-pose benchmark."""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from placebench.cli.arguments import bounded_int
from placebench.exceptions import InvalidChoiceError
from placebench.runner.executor import default_workers


def _stable_pose(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from placebench.choices import parse_choice
    from placebench.evaluation.stable_pose_benchmark import InputCondition, run_benchmark, summarize
    from placebench.pipeline.catalog import STABLE_POSE

    if args.algo is None:
        algorithms = list(STABLE_POSE.builtin_names())
    else:
        algorithms = [a.strip() for a in args.algo.split(",") if a.strip()]
    if not algorithms:
        raise InvalidChoiceError("stable_pose algorithm", args.algo, STABLE_POSE.names())
    for a in algorithms:
        STABLE_POSE.check_requirements(a)  # unknown names fail here, before any work
    conditions = [
        parse_choice(InputCondition, c, "input condition") for c in args.conditions.split(",") if c.strip()
    ]
    if not conditions:
        raise InvalidChoiceError("input condition", args.conditions, [c.value for c in InputCondition])
    objects = [o.strip() for o in args.objects.split(",")] if args.objects else None
    if objects:
        from placebench.scene.object_definition import named_object

        for o in objects:
            named_object(o)

    def progress(msg: str) -> None:
        if not args.quiet:
            print(f"  {msg}", file=sys.stderr, flush=True)

    t0 = time.perf_counter()
    from placebench.config import ObjectSetKind

    kinds = (ObjectSetKind.ALL, ObjectSetKind.REAL, ObjectSetKind.EVERY, ObjectSetKind.PROCEDURAL)
    sets = {k.value: k for k in kinds}
    if args.set not in sets:
        raise InvalidChoiceError("object set", args.set, list(sets))
    object_set = sets[args.set]
    workers = args.workers if args.workers is not None else default_workers()
    with contextlib.ExitStack() as stack:
        mapper: Callable[..., Iterator[Any]] = map  # one object after another, here
        if workers > 1:
            from placebench.runner.isolation import process_context

            pool = ProcessPoolExecutor(max_workers=workers, mp_context=process_context())
            mapper = stack.enter_context(pool).map
        table = run_benchmark(
            objects, algorithms, conditions, args.seed, progress, object_set, args.count, mapper
        )
    summary = summarize(table)
    summary["workers"] = workers  # the rows' time_ms were taken with this many objects at a time
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table.to_parquet(out / "stable_pose.parquet", index=False)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(
        f"{'algorithm':14s} {'success':>9s} {'rate':>6s} {'95% CI':>15s} {'target':>6s} met  "
        f"face-in-truth  median ms"
    )
    for g in summary["groups"]:
        m = g["metrics"]["stable_pose"]
        met = "yes" if m["met"] else "no"
        print(
            f"{g['algorithms']['stable_pose']:14s} {m['successes']:4d}/{m['trials']:<4d} {m['rate']:6.1%} "
            f"[{m['ci_low']:5.1%}, {m['ci_high']:5.1%}] {m['target']:6.0%} {met:3s}  "
            f"{g['face_in_truth_rate']:12.1%}  {g['median_time_ms']:9.2f}"
        )
    print(
        f"wrote {out / 'stable_pose.parquet'} and {out / 'summary.json'} "
        f"({time.perf_counter() - t0:.0f} s, {workers} worker{'s' if workers > 1 else ''})"
    )
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Adds stable-pose to the ``placebench`` command's subparsers."""
    sp = sub.add_parser("stable-pose", help="run the robot-free stable-pose benchmark")
    sp.add_argument("--out", required=True, help="output directory")
    sp.add_argument(
        "--objects", default="", help="comma-separated object names (default: every object of --set)"
    )
    sp.add_argument(
        "--set",
        default="all",
        help="object set: all (the parametric named set), real (the scans), every (both) or procedural "
        "(random irregular solids, --count of them)",
    )
    sp.add_argument(
        "--count",
        type=bounded_int(1, 100_000),
        default=60,
        help="procedural objects drawn with --set procedural (default 60)",
    )
    sp.add_argument(
        "--algo",
        default=None,
        help="comma-separated stable_pose algorithms (default: every built-in)",
    )
    sp.add_argument("--conditions", default="perfect,scan,partial", help="perfect, scan, partial")
    sp.add_argument("--seed", type=bounded_int(0, 2**63 - 1), default=0, help="master seed")
    sp.add_argument(
        "--workers",
        type=bounded_int(1, 1024),
        default=None,
        help="objects benchmarked in parallel processes (default: the cores); the rows are the "
        "same for any count, the times per call are taken under that load",
    )
    sp.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    sp.set_defaults(func=_stable_pose)
