"""``placebench report``, ``nightly`` and ``diff``: HTML reports, trends, regression gates, paired runs."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from placebench.report.regression import Change


def _print_regressions(changes: Sequence[Change]) -> int:
    """Prints every regression; returns how many there are."""
    regressions = [c for c in changes if c.regression]
    for c in regressions:
        print(f"REGRESSION {c.describe()}")
    return len(regressions)


def _report(args: argparse.Namespace) -> int:
    from pathlib import Path

    from placebench.report.html_report import write_report

    page, changes = write_report(
        [Path(d) for d in args.results], Path(args.out), Path(args.baseline) if args.baseline else None
    )
    count = _print_regressions(changes)
    print(f"wrote {page} and {Path(args.out) / 'regressions.txt'} ({count} regressions)")
    if args.fail_on_regression and not changes:
        print(
            "placebench: regression gate FAILED: nothing was compared (a suite needs two result "
            "directories of the same suite and benchmark version, or --baseline of the same suite)",
            file=sys.stderr,
        )
        return 1
    return 1 if count and args.fail_on_regression else 0


def _nightly(args: argparse.Namespace) -> int:
    from pathlib import Path

    from placebench.report.nightly import load_nightly, run_nightly
    from placebench.runner.executor import ExecutorKind

    cfg = load_nightly(Path(args.config))
    page, changes = run_nightly(cfg, executor=ExecutorKind.parse(args.executor), address=args.address)
    count = _print_regressions(changes)
    print(f"wrote {page} ({count} regressions against the previous night)")
    fail = cfg.fail_on_regression or args.fail_on_regression
    if fail and not changes:
        nights = len(json.loads((cfg.results / "index.json").read_text())["nights"])
        if nights > 1:
            print(
                "placebench: regression gate FAILED: no earlier night of this benchmark version could "
                "be compared with tonight's results",
                file=sys.stderr,
            )
            return 1
        print("the first night: nothing to compare against yet (the gate passes)", file=sys.stderr)
    return 1 if count and fail else 0


def _diff(args: argparse.Namespace) -> int:
    from pathlib import Path

    from placebench.atomic_io import atomic_write
    from placebench.report.run_diff import ALPHA, diff_runs, format_diff

    diff = diff_runs(args.a, args.b, args.metric, args.by, (args.group_a, args.group_b))
    print(format_diff(diff))
    if args.json:
        atomic_write(Path(args.json), (json.dumps(diff.as_dict(), indent=1, default=str) + "\n").encode())
        print(f"wrote {args.json}")
    if args.fail_if_worse and diff.worse:
        c = diff.overall
        print(
            f"placebench: B is worse than A: {c.difference:+.1%} {diff.metric} "
            f"({c.only_a} lost, {c.only_b} gained, McNemar p = {c.p_value:.3g} < {ALPHA})",
            file=sys.stderr,
        )
        return 1
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Adds report and nightly to the ``placebench`` command's subparsers."""
    rep = sub.add_parser("report", help="write a self-contained HTML report of result directories")
    rep.add_argument("results", nargs="+", help="result directories, oldest first")
    rep.add_argument("--out", required=True, help="report directory (index.html, regressions.txt)")
    rep.add_argument("--baseline", default=None, help="compare against this result directory")
    rep.add_argument("--fail-on-regression", action="store_true", help="exit 1 if a metric regressed")
    rep.set_defaults(func=_report)
    nightly = sub.add_parser("nightly", help="run the suites of a nightly config, index, report with trends")
    nightly.add_argument("--config", required=True, help="nightly TOML (see placebench.report.nightly)")
    nightly.add_argument("--fail-on-regression", action="store_true", help="exit 1 if a metric regressed")
    nightly.add_argument("--executor", default="local", help="where trials run: local or ray")
    nightly.add_argument("--address", default=None, help="Ray cluster address (auto, HOST:PORT)")
    nightly.set_defaults(func=_nightly)
    diff = sub.add_parser(
        "diff", help="pair two runs of the same trials: gained, lost, paired difference, McNemar"
    )
    diff.add_argument("a", help="run A's directory (the baseline)")
    diff.add_argument("b", help="run B's directory (same suite, settings and master seed)")
    diff.add_argument("--metric", default="placing", help="per-trial success column (default placing)")
    diff.add_argument("--by", default=None, help="also break down by a trials column, e.g. object_class")
    diff.add_argument("--group-a", type=int, default=0, help="run A's algorithm group (compare runs)")
    diff.add_argument("--group-b", type=int, default=0, help="run B's algorithm group")
    diff.add_argument("--json", default=None, metavar="PATH", help="also write the diff as JSON")
    diff.add_argument(
        "--fail-if-worse",
        action="store_true",
        help="exit 1 if B does worse than A with exact McNemar p < 0.05 (a paired regression gate)",
    )
    diff.set_defaults(func=_diff)
