"""The ``placebench`` command line: one module per command family.

Commands:
    demo, list, scene, version (:mod:`placebench.cli.explore`): drive the PR2 through a short
        demonstration; list suites, objects or algorithms; generate one trial's scene and write
        its MJCF; print versions.
    stable-pose (:mod:`placebench.cli.stable_pose`): the robot-free stable-pose benchmark.
    run, compare (:mod:`placebench.cli.runs`): run a suite of placing trials and judge them;
        run the same trials for several plug-ins with paired statistics.
    report, nightly (:mod:`placebench.cli.reports`): HTML reports with trends and regressions;
        the suites of a nightly configuration.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence

from placebench.cli import explore, reports, runs, stable_pose
from placebench.exceptions import PlacebenchError

logger = logging.getLogger("placebench")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``placebench`` command."""
    parser = argparse.ArgumentParser(
        prog="placebench",
        description="MuJoCo benchmark suite for robotic placing of unknown objects (PR2).",
    )
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for family in (explore, stable_pose, runs, reports):
        family.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; returns the exit code (2 for bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.WARNING - 10 * min(args.verbose, 2),
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        return int(args.func(args))
    except PlacebenchError as exc:
        print(f"placebench: error: {exc}", file=sys.stderr)
        return 2
