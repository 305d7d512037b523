"""``placebench demos``: the pipeline's successful trials as robomimic-style HDF5 demonstrations."""

from __future__ import annotations

import argparse
import sys

from placebench.cli.arguments import bounded_float, bounded_int


def _demos(args: argparse.Namespace) -> int:
    from pathlib import Path

    from placebench.config import ConfigError, load_suite
    from placebench.env.demonstrations import write_demos

    out = Path(args.out)
    if out.suffix not in (".hdf5", ".h5"):
        raise ConfigError(f"--out {out}: demonstrations are written as HDF5, name the file *.hdf5")
    suite = load_suite(args.suite, args.set)
    interactive = sys.stderr.isatty() and not args.quiet

    def progress(done: int, total: int, kept: int) -> None:
        if interactive:
            end = "\n" if done == total else ""
            print(
                f"\r\x1b[Ktrial {done}/{total}: {kept} demonstrations", end=end, file=sys.stderr, flush=True
            )

    kept = write_demos(suite, args.trials, out, args.seed, args.control_period, progress)
    print(f"wrote {out}: {kept} demonstrations from {args.trials} trials of {suite.name}")
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Adds demos to the ``placebench`` command's subparsers."""
    demos = sub.add_parser("demos", help="record the pipeline's successful trials as HDF5 demonstrations")
    demos.add_argument("--suite", default="basic", help="suite name from tasks/ (default basic)")
    demos.add_argument("--trials", type=bounded_int(1, 10**6), default=10, help="trials to run (default 10)")
    demos.add_argument(
        "--seed", type=bounded_int(0, 2**63 - 1), default=None, help="master seed (default: the suite's)"
    )
    demos.add_argument("--out", required=True, help="the HDF5 file to write")
    demos.add_argument(
        "--control-period",
        type=bounded_float(0.01, 1.0),
        default=0.01,
        help="simulated s per step (default 0.01: the simulation's own, which replays exactly)",
    )
    demos.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a suite setting"
    )
    demos.add_argument("-q", "--quiet", action="store_true", help="no progress line")
    demos.set_defaults(func=_demos)
