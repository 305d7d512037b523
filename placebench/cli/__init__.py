"""The ``placebench`` command line: one module per command family.

Commands:
    demo, list, scene, version (:mod:`placebench.cli.explore`): drive the PR2 through a short
        demonstration; list suites, objects or algorithms; generate one trial's scene and write
        its MJCF; print versions.
    stable-pose (:mod:`placebench.cli.stable_pose`): the robot-free stable-pose benchmark.
    run, compare (:mod:`placebench.cli.runs`): run a suite of placing trials and judge them;
        run the same trials for several plug-ins with paired statistics.
    show, rerun, video, view (:mod:`placebench.cli.trials`): one trial of a run: its stages,
        products and log; run again in this process; rendered to MP4; replayed in the viewer.
    demos (:mod:`placebench.cli.learning`): the pipeline's successful trials as HDF5 demonstrations.
    report, nightly (:mod:`placebench.cli.reports`): HTML reports with trends and regressions;
        the suites of a nightly configuration.
"""

from __future__ import annotations

import argparse
import logging
import os
import shlex
import sys
import tempfile
import time
import traceback
from collections.abc import Sequence
from pathlib import Path

from placebench import __version__
from placebench.cli import explore, learning, reports, runs, stable_pose, trials
from placebench.exceptions import PlacebenchError, RunInterruptedError, os_error_reason

logger = logging.getLogger("placebench")

#: Environment variable naming the directory of internal errors' traceback logs.
LOG_DIR_ENV = "PLACEBENCH_LOG_DIR"
#: Exit status of an internal error (a bug: the message names the traceback's log file).
INTERNAL_ERROR = 3
#: Exit status of an interrupted command (128 + SIGINT, as shells report it).
INTERRUPTED = 130


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``placebench`` command."""
    parser = argparse.ArgumentParser(
        prog="placebench",
        description="MuJoCo benchmark suite for robotic placing of unknown objects (PR2).",
        epilog=(
            "Exit status: 0 done, 1 a regression gate failed, 2 bad input (the message names it), "
            f"{INTERNAL_ERROR} an internal error (the message names a log file with the traceback), "
            f"{INTERRUPTED} interrupted (the message gives the command that resumes)."
        ),
    )
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    parser.add_argument("--debug", action="store_true", help="let errors raise with their Python traceback")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for family in (explore, stable_pose, runs, trials, reports, learning):
        family.register(sub)
    return parser


def crash_log_dir() -> Path:
    """Where internal errors' tracebacks go: ``$PLACEBENCH_LOG_DIR`` or the user's cache."""
    env = os.environ.get(LOG_DIR_ENV)
    if env:
        return Path(env)
    cache = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(cache) / "placebench" / "logs"


def _write_crash_log(argv: Sequence[str]) -> Path | None:
    """Writes the current exception's traceback to a new log file; returns its path."""
    text = f"placebench {__version__}\ncommand: {shlex.join(['placebench', *argv])}\n\n"
    text += traceback.format_exc()
    for directory in (crash_log_dir(), Path(tempfile.gettempdir())):
        try:
            directory.mkdir(parents=True, exist_ok=True)
            fd, name = tempfile.mkstemp(
                dir=directory, prefix=f"crash-{time.strftime('%Y%m%d-%H%M%S')}-", suffix=".log"
            )
            with os.fdopen(fd, "w") as fh:
                fh.write(text)
            return Path(name)
        except OSError:
            continue
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; returns the exit status (see ``placebench --help``).

    One rule for every command: a user's mistake is one or two lines on stderr naming the file,
    key or value and what is valid, with exit status 2; an internal error is a short message and
    the path of a log file holding the traceback. ``--debug`` lets both raise.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # usage errors (2, with argparse's message) and --help (0)
        return exc.code if isinstance(exc.code, int) else 2
    args.argv = argv  # the command as given (``run`` prints it back to resume an interrupted run)
    logging.basicConfig(
        level=logging.WARNING - 10 * min(args.verbose, 2),
        format="%(levelname)s %(name)s: %(message)s",
    )
    if args.debug:
        return int(args.func(args))
    try:
        code = int(args.func(args))
        sys.stdout.flush()  # a closed pipe shows here, inside the handlers, not at exit
        return code
    except RunInterruptedError as exc:
        print(f"placebench: {exc}", file=sys.stderr)
        return INTERRUPTED
    except PlacebenchError as exc:
        print(f"placebench: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("placebench: interrupted", file=sys.stderr)
        return INTERRUPTED
    except BrokenPipeError:  # the reader went away (placebench list ... | head): not an error
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except OSError as exc:
        print(f"placebench: error: {os_error_reason(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:  # an internal error: a short line here, the traceback in a file
        log = _write_crash_log(argv)
        where = f"; the traceback is in {log}" if log else ""
        print(
            f"placebench: internal error: {type(exc).__name__}: {str(exc)[:300]}{where}. "
            "Please report it with that file (or rerun with --debug).",
            file=sys.stderr,
        )
        return INTERNAL_ERROR
