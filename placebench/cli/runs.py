"""``placebench run`` and ``compare``: suites of trials, and paired comparisons of plug-ins."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pathlib import Path

    from placebench.runner.suite_runner import Progress, RunOptions


def _progress_printer(quiet: bool) -> Callable[[Progress], None] | None:
    """The progress bar on stderr: redrawn in place on a terminal, a line per trial in a log."""
    if quiet:
        return None
    from placebench.runner.suite_runner import format_progress

    interactive = sys.stderr.isatty()

    def progress(p: Progress) -> None:
        line = format_progress(p)
        if interactive:
            print(f"\r{line}", end="" if p.done < p.total else "\n", file=sys.stderr, flush=True)
        elif p.last is not None or p.done == 0:
            print(line, file=sys.stderr, flush=True)

    return progress


def _run_options(args: argparse.Namespace, out: Path, **specific: Any) -> RunOptions:
    """The options ``run`` and ``compare`` share, read from ``args``, plus the command's own."""
    from placebench.runner.executor import ExecutorKind
    from placebench.runner.suite_runner import RunOptions

    return RunOptions(
        suite=args.suite,
        out=out,
        trials=args.trials,
        master_seed=args.seed,
        workers=args.workers,
        algorithms=tuple(args.algo),
        overrides=tuple(args.set),
        executor=ExecutorKind.parse(args.executor),
        address=args.address,
        **specific,
    )


def _run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from placebench.evaluation.acceptance import acceptance_table
    from placebench.runner.isolation import TrialLimits
    from placebench.runner.suite_runner import run_suite
    from placebench.runner.trial_spec import ImagePolicy

    out = Path(args.out) if args.out else Path("results") / f"{args.suite}-{time.strftime('%Y%m%d-%H%M%S')}"
    options = _run_options(
        args,
        out,
        objects_dir=args.objects,
        resume=args.resume,
        limits=TrialLimits(args.time_limit, int(args.memory_limit * 1024**3) if args.memory_limit else None),
        images=ImagePolicy.parse(args.images),
    )
    result = run_suite(options, _progress_printer(args.quiet))
    print(acceptance_table(result.summary))
    print(f"wrote {result.out}/trials.parquet, summary.json, config.toml ({result.ran} trials run now)")
    return 0


def _compare(args: argparse.Namespace) -> int:
    from pathlib import Path

    from placebench.pipeline.algorithms import AlgorithmSpecError, parse_choice
    from placebench.report.compare import compare_table, format_comparisons
    from placebench.runner.suite_runner import run_suite
    from placebench.runner.trial_spec import ImagePolicy

    compared = [c for c in args.algo if "," in c]
    if len(compared) != 1:
        raise AlgorithmSpecError(
            "compare needs exactly one --algo STAGE=A,B[,C...] with the alternatives to compare "
            f"(got {args.algo or 'none'}); other stages may be fixed with STAGE=NAME"
        )
    stage, _ = parse_choice(compared[0])
    out = Path(args.out) if args.out else Path("results") / f"compare-{args.suite}-{stage}"
    options = _run_options(
        args,
        out,
        resume=(out / "run.json").is_file(),  # the same command again reads what is there
        images=ImagePolicy.NONE,
    )

    result = run_suite(options, _progress_printer(args.quiet))
    rows = compare_table(result.table, stage, args.metric, args.by)
    text = format_comparisons(rows, args.by, args.metric)
    print(text)
    (out / "comparison.txt").write_text(text + "\n")
    print(f"wrote {out}/trials.parquet, summary.json, comparison.txt")
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Adds run and compare to the ``placebench`` command's subparsers."""
    run = sub.add_parser("run", help="run a suite of placing trials and judge them")
    run.add_argument(
        "--suite", default="basic", help="suite name (default basic; see 'placebench list suites')"
    )
    run.add_argument("--trials", type=int, default=None, help="number of trials (default: the suite's)")
    run.add_argument("--seed", type=int, default=None, help="master seed (default: the suite's)")
    run.add_argument("--workers", type=int, default=None, help="trials in parallel (default: the cores)")
    run.add_argument(
        "--algo",
        action="append",
        default=[],
        metavar="STAGE=NAME[,NAME...]",
        help="choose a plug-in; several names for one stage run each on the same trials",
    )
    run.add_argument("--objects", default=None, help="directory of user meshes to hold instead")
    run.add_argument("--out", default=None, help="output directory (default: results/SUITE-DATE-TIME)")
    run.add_argument("--resume", action="store_true", help="run only the trials missing in --out")
    run.add_argument("--time-limit", type=float, default=600.0, help="wall seconds per trial (default 600)")
    run.add_argument(
        "--memory-limit",
        type=float,
        default=8.0,
        help="GiB of address space per trial, 0 for none (default 8)",
    )
    run.add_argument("--images", default="none", help="start/end PNGs: none, failures or all (needs OpenGL)")
    run.add_argument("--executor", default="local", help="where trials run: local or ray")
    run.add_argument(
        "--address", default=None, help="Ray cluster address (auto, HOST:PORT); default: local Ray"
    )
    run.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a suite setting"
    )
    run.add_argument("-q", "--quiet", action="store_true", help="no progress bar (for CI logs)")
    run.set_defaults(func=_run)
    cmp = sub.add_parser("compare", help="run (or read) the same trials for several algorithms; paired stats")
    cmp.add_argument("--suite", default="basic", help="suite name (default basic)")
    cmp.add_argument(
        "--algo",
        action="append",
        default=[],
        metavar="STAGE=A,B[,C...]",
        help="the alternatives to compare (once); other stages may be fixed with STAGE=NAME",
    )
    cmp.add_argument("--trials", type=int, default=None, help="number of trials (default: the suite's)")
    cmp.add_argument("--seed", type=int, default=None, help="master seed (default: the suite's)")
    cmp.add_argument("--workers", type=int, default=None, help="trials in parallel (default: the cores)")
    cmp.add_argument("--out", default=None, help="output directory (default: results/compare-SUITE-STAGE)")
    cmp.add_argument("--by", default=None, help="also break down by a trials column, e.g. clutter_level")
    cmp.add_argument("--metric", default="placing", help="per-trial success column (default placing)")
    cmp.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a suite setting"
    )
    cmp.add_argument("--executor", default="local", help="where trials run: local or ray")
    cmp.add_argument(
        "--address", default=None, help="Ray cluster address (auto, HOST:PORT); default: local Ray"
    )
    cmp.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    cmp.set_defaults(func=_compare)
