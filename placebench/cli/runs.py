"""``placebench run`` and ``compare``: suites of trials, and paired comparisons of plug-ins."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from placebench.cli.arguments import bounded_float, bounded_int

#: The suite of ``run`` and ``compare`` without ``--suite`` or ``--suite-file``.
DEFAULT_SUITE = "basic"

if TYPE_CHECKING:
    from pathlib import Path

    from placebench.runner.progress import Progress, RunPlan
    from placebench.runner.suite_runner import RunOptions


def _progress_printer(quiet: bool) -> Callable[[Progress], None] | None:
    """The progress bar on stderr: redrawn in place on a terminal, a line per trial in a log."""
    if quiet:
        return None
    from placebench.runner.progress import format_progress

    interactive = sys.stderr.isatty()

    def progress(p: Progress) -> None:
        line = format_progress(p)
        if interactive:  # back to the line's start and clear it: no stray characters of a longer line
            print(f"\r\x1b[K{line}", end="" if p.done < p.total else "\n", file=sys.stderr, flush=True)
        elif p.last is not None or p.done == 0:
            print(line, file=sys.stderr, flush=True)

    return progress


def _header_printer(quiet: bool) -> Callable[[RunPlan], None] | None:
    """The header line before the progress bar (suite, trials, workers, algorithms, out)."""
    if quiet:
        return None

    def header(plan: RunPlan) -> None:
        print(plan.header(), file=sys.stderr, flush=True)

    return header


def _line_printer(quiet: bool) -> Callable[[str], None] | None:
    """Lines of work before the first trial (objects being prepared), on the terminal."""
    if quiet:
        return None

    def line(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    return line


def _run_options(args: argparse.Namespace, out: Path, **specific: Any) -> RunOptions:
    """The options ``run`` and ``compare`` share, read from ``args``, plus the command's own."""
    from placebench.runner.executor import ExecutorKind
    from placebench.runner.suite_runner import RunOptions

    return RunOptions(
        suite=args.suite or DEFAULT_SUITE,
        suite_file=args.suite_file,
        out=out,
        trials=args.trials,
        master_seed=args.seed,
        workers=args.workers,
        algorithms=tuple(args.algo),
        overrides=tuple(args.set),
        executor=ExecutorKind.parse(args.executor),
        address=args.address,
        resume_command=_resume_command(out, getattr(args, "argv", ())),
        stacks=tuple(_stacks(args)),
        **specific,
    )


def _stacks(args: argparse.Namespace) -> list[str]:
    """The ``--stack`` names given (each once, in order)."""
    names = [n.strip() for given in args.stack for n in given.split(",") if n.strip()]
    return list(dict.fromkeys(names))


def _resume_command(out: Path, argv: Sequence[str]) -> str:
    """The command that finishes the run in ``out``: ``argv`` with ``--out OUT`` and ``--resume``.

    Global options before the command (``-v``, ``--debug``) are kept; ``compare`` resumes by
    itself when its output directory holds the run, so it gets no ``--resume``.
    """
    words = list(argv)
    start = next((i for i, w in enumerate(words) if w in ("run", "compare")), None)
    if start is None:  # not from the command line: the essentials
        words, start = ["run"], 0
    kept: list[str] = words[: start + 1]
    skip = False
    for word in words[start + 1 :]:
        if skip:
            skip = False
        elif word == "--out":
            skip = True
        elif word != "--resume" and not word.startswith("--out="):
            kept.append(word)
    extra = ["--out", str(out)] + (["--resume"] if words[start] == "run" else [])
    return shlex.join(["placebench", *kept, *extra])


def _suite_label(args: argparse.Namespace) -> str:
    from pathlib import Path

    return Path(args.suite_file).stem if args.suite_file else (args.suite or DEFAULT_SUITE)


def _run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from placebench.evaluation.acceptance import acceptance_table
    from placebench.evaluation.failure_breakdown import format_breakdown, format_strikes
    from placebench.runner.isolation import TrialLimits
    from placebench.runner.suite_runner import run_suite
    from placebench.runner.trial_spec import ArtifactPolicy

    label = _suite_label(args)
    out = Path(args.out) if args.out else Path("results") / f"{label}-{time.strftime('%Y%m%d-%H%M%S')}"
    options = _run_options(
        args,
        out,
        objects_dir=args.objects,
        resume=args.resume,
        limits=TrialLimits(args.time_limit, int(args.memory_limit * 1024**3) if args.memory_limit else None),
        images=ArtifactPolicy.parse(args.images),
        record=ArtifactPolicy.parse(args.record, "--record"),
    )
    result = run_suite(
        options, _progress_printer(args.quiet), _header_printer(args.quiet), _line_printer(args.quiet)
    )
    print(acceptance_table(result.summary))
    breakdown = format_breakdown(result.table)
    if breakdown:
        print(breakdown.replace("RUN", str(result.out)))
    strikes = format_strikes(result.table)
    if strikes:
        print(strikes)
    print(f"wrote {result.out}/trials.parquet, summary.json, config.toml ({result.ran} trials run now)")
    return 0


def _compare(args: argparse.Namespace) -> int:
    from pathlib import Path

    from placebench.pipeline.algorithms import AlgorithmSpecError, parse_choice
    from placebench.report.compare import STACK, check_columns, compare_table, format_comparisons
    from placebench.runner.suite_runner import run_suite
    from placebench.runner.trial_spec import ArtifactPolicy

    compared = [c for c in args.algo if "," in c]
    stacks = _stacks(args)
    if len(stacks) > 1 and not compared:
        stage, alternatives = STACK, f"stack={','.join(stacks)}"
    elif len(compared) == 1 and len(stacks) <= 1:
        stage, _ = parse_choice(compared[0])
        alternatives = compared[0]
    else:
        raise AlgorithmSpecError(
            "compare needs exactly one --algo STAGE=A,B[,C...] with the alternatives to compare, or "
            f"--stack A,B[,C...] with whole stacks (got --algo {args.algo or 'none'}, --stack "
            f"{stacks or 'none'}); other stages may be fixed with STAGE=NAME"
        )
    check_columns(args.metric, args.by)  # before any trial, not after an hour
    out = Path(args.out) if args.out else Path("results") / compare_directory(args, stage, alternatives)
    options = _run_options(
        args,
        out,
        resume=(out / "run.json").is_file(),  # the same command again reads what is there
        images=ArtifactPolicy.NONE,
    )

    result = run_suite(
        options, _progress_printer(args.quiet), _header_printer(args.quiet), _line_printer(args.quiet)
    )
    check_columns(args.metric, args.by, result.table)
    rows = compare_table(result.table, stage, args.metric, args.by)
    text = format_comparisons(rows, args.by, args.metric)
    print(text)
    (out / "comparison.txt").write_text(text + "\n")
    print(f"wrote {out}/trials.parquet, summary.json, comparison.txt")
    return 0


def compare_directory(args: argparse.Namespace, stage: str, alternatives: str) -> str:
    """``compare``'s default output directory: its own for each comparison.

    Named by the suite, the stage and its alternatives, and a hash of everything else that
    decides the trials (suite file, trials, seed, fixed stages, overrides): the same command
    again finds (and resumes) its directory; another comparison of the same stage gets another.
    """
    import hashlib
    import re

    names = alternatives.partition("=")[2].split(",")
    key = json.dumps(
        [
            args.suite,
            args.suite_file,
            args.trials,
            args.seed,
            sorted(args.algo),
            list(args.set),
            _stacks(args),
        ],
        default=str,
    )
    digest = hashlib.sha256(key.encode()).hexdigest()[:8]
    slug = re.sub(r"[^A-Za-z0-9_.-]+", "_", "-vs-".join(n.strip() for n in names))[:60]
    return f"compare-{_suite_label(args)}-{stage}-{slug}-{digest}"


def _suite_arguments(parser: argparse.ArgumentParser) -> None:
    suite = parser.add_mutually_exclusive_group()
    suite.add_argument(
        "--suite", default=None, help="suite name from tasks/ (default basic; 'placebench list suites')"
    )
    suite.add_argument("--suite-file", default=None, metavar="PATH", help="a suite TOML file elsewhere")


def _stack_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--stack",
        action="append",
        default=[],
        metavar="NAME[,NAME...]",
        help="named algorithm stacks from stacks/ ('placebench list stacks'); several run on the same trials",
    )


def _count_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--trials", type=bounded_int(1, 10**7), default=None, help="number of trials (default: the suite's)"
    )
    parser.add_argument(
        "--seed", type=bounded_int(0, 2**63 - 1), default=None, help="master seed (default: the suite's)"
    )
    parser.add_argument(
        "--workers", type=bounded_int(1, 1024), default=None, help="trials in parallel (default: the cores)"
    )


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Adds run and compare to the ``placebench`` command's subparsers."""
    run = sub.add_parser("run", help="run a suite of placing trials and judge them")
    _suite_arguments(run)
    _count_arguments(run)
    run.add_argument(
        "--algo",
        action="append",
        default=[],
        metavar="STAGE=NAME[,NAME...]",
        help="choose a plug-in; several names for one stage run each on the same trials",
    )
    _stack_argument(run)
    run.add_argument("--objects", default=None, help="directory of user meshes to hold instead")
    run.add_argument("--out", default=None, help="output directory (default: results/SUITE-DATE-TIME)")
    run.add_argument("--resume", action="store_true", help="run only the trials missing in --out")
    run.add_argument(
        "--time-limit",
        type=bounded_float(0.0, 86400.0, low_open=True, unit="s"),
        default=600.0,
        help="wall seconds per trial (default 600)",
    )
    run.add_argument(
        "--memory-limit",
        type=bounded_float(0.0, 1024.0, unit="GiB"),
        default=8.0,
        help="GiB of address space per trial, 0 for none (default 8)",
    )
    run.add_argument("--images", default="none", help="start/end PNGs: none, failures or all (needs OpenGL)")
    run.add_argument(
        "--record",
        default="failures",
        help="keep trials' recordings (placebench view/video): none, failures (default) or all",
    )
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
    _suite_arguments(cmp)
    cmp.add_argument(
        "--algo",
        action="append",
        default=[],
        metavar="STAGE=A,B[,C...]",
        help="the alternatives to compare (once); other stages may be fixed with STAGE=NAME",
    )
    _stack_argument(cmp)
    _count_arguments(cmp)
    cmp.add_argument(
        "--out",
        default=None,
        help="output directory (default: results/compare-SUITE-STAGE-A-vs-B-HASH, one per comparison)",
    )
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
