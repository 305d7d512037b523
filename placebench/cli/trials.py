"""``placebench show``, ``rerun``, ``video`` and ``view``: one trial of a run, seen and run again."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from placebench.cli.arguments import bounded_float, bounded_int
from placebench.outcomes import ending_text

if TYPE_CHECKING:
    from placebench.replay.run_directory import RunDirectory, TrialId

#: ``--trials`` value of ``video`` that renders every failed trial.
FAILURES = "failures"


def _trial(args: argparse.Namespace) -> tuple[RunDirectory, TrialId]:
    from placebench.replay.run_directory import RunDirectory

    run = RunDirectory(args.run)
    return run, run.trial_id(args.trial, args.group)


def _show(args: argparse.Namespace) -> int:
    from placebench.replay.trial_summary import describe

    run, tid = _trial(args)
    print(describe(run, tid, args.log_lines))
    return 0


def _rerun(args: argparse.Namespace) -> int:
    from placebench.replay.rerun import rerun

    run, tid = _trial(args)
    choices = tuple(args.algo)
    what = f" with {', '.join(choices)}" if choices else " again"
    print(f"running {run.row(tid).get('suite')} {tid}{what} in this process ...", file=sys.stderr)
    result = rerun(run, tid, choices)
    for note in result.version_notes:
        print(f"note: {note}")
    row = result.row
    if choices:
        print(f"outcome stored: {ending_text(result.stored)}")
    print(f"outcome now: {ending_text(row)}")
    if result.reproduced:
        print(f"reproduced: every column of the stored row matches ({len(row)} columns)")
        return 0
    print(f"{'changed' if choices else 'NOT reproduced'}: {len(result.differences)} columns differ")
    for d in result.differences:
        print(f"  {d.column}: stored {d.stored!r}, now {d.now!r}")
    return 0 if choices else 1


def _video(args: argparse.Namespace) -> int:
    from pathlib import Path

    from placebench.exceptions import PlacebenchError
    from placebench.replay.frames import FrameStyle
    from placebench.replay.run_directory import RunDirectory
    from placebench.replay.video import VideoOptions, write_video

    run = RunDirectory(args.run)
    if (args.trial is None) == (args.trials is None):
        raise PlacebenchError("video needs --trial N, or --trials failures (every failed trial)")
    if args.trials is not None and args.trials != FAILURES:
        raise PlacebenchError(f"--trials {args.trials!r}: the valid value is {FAILURES!r}")
    tids = [run.trial_id(args.trial, args.group)] if args.trial is not None else run.failures()
    if args.out and len(tids) != 1:
        raise PlacebenchError("--out names one file; with --trials failures use --out-dir")
    options = VideoOptions(
        fps=args.fps, speed=args.speed, style=FrameStyle(width=args.width, height=args.width * 3 // 4)
    )
    missing = [t for t in tids if not run.recording_path(t).is_file()]
    if args.trials is not None and missing:
        print(
            f"{len(missing)} failed trials have no recording (their runs used --record none)", file=sys.stderr
        )
        tids = [t for t in tids if t not in missing]
    directory = Path(args.out_dir) if args.out_dir else run.path / "videos"
    interactive = sys.stderr.isatty()
    for n, tid in enumerate(tids, 1):
        path = Path(args.out) if args.out else directory / f"{tid.stem}.mp4"

        def progress(done: int, total: int, tid: TrialId = tid, n: int = n) -> None:
            if interactive and (done % 10 == 0 or done == total):
                print(
                    f"\r\x1b[K[{n}/{len(tids)}] {tid}: frame {done}/{total}",
                    end="",
                    file=sys.stderr,
                    flush=True,
                )

        frames = write_video(run, tid, path, options, progress)
        if interactive:
            print("\r\x1b[K", end="", file=sys.stderr)
        print(f"wrote {path} ({frames} frames, {frames / args.fps:.1f} s at {args.speed:g}x)")
    if not tids:
        print("no trials to render")
    return 0


def _view(args: argparse.Namespace) -> int:
    from placebench.replay.viewer import view

    run, tid = _trial(args)
    view(run, tid, args.speed)
    return 0


def _trial_arguments(parser: argparse.ArgumentParser, required: bool = True) -> None:
    parser.add_argument("run", help="the run's output directory (placebench run --out)")
    parser.add_argument(
        "--trial", type=bounded_int(0, 10**7), required=required, default=None, help="trial index"
    )
    parser.add_argument(
        "--group", type=bounded_int(0, 10**4), default=None, help="algorithm group (default 0: the first)"
    )


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Adds show, rerun, video and view to the ``placebench`` command's subparsers."""
    show = sub.add_parser("show", help="print one trial: stages, times, products, failure and log")
    _trial_arguments(show)
    show.add_argument(
        "--log-lines", type=bounded_int(0, 10**6), default=200, help="log lines shown (default 200)"
    )
    show.set_defaults(func=_show)
    again = sub.add_parser("rerun", help="run one trial again in this process (pdb works); check its row")
    _trial_arguments(again)
    again.add_argument(
        "--algo",
        action="append",
        default=[],
        metavar="STAGE=NAME",
        help="what if: this plug-in at a point instead of the run's (repeatable); the columns that "
        "change are listed and the exit status is 0",
    )
    again.set_defaults(func=_rerun)
    video = sub.add_parser("video", help="render recorded trials to MP4 headless (MUJOCO_GL=egl)")
    _trial_arguments(video, required=False)
    video.add_argument("--trials", default=None, help="'failures': every failed trial with a recording")
    video.add_argument("--out", default=None, help="the MP4 file (default RUN/videos/gGGG-tTTTTTT.mp4)")
    video.add_argument("--out-dir", default=None, help="directory for --trials failures (default RUN/videos)")
    video.add_argument(
        "--speed", type=bounded_float(0.05, 100.0), default=4.0, help="simulated s per video s (default 4)"
    )
    video.add_argument("--fps", type=bounded_int(1, 120), default=30, help="frames per second (default 30)")
    video.add_argument(
        "--width", type=bounded_int(64, 1920), default=640, help="frame width, px (default 640)"
    )
    video.set_defaults(func=_video)
    viewer = sub.add_parser("view", help="replay a recorded trial in MuJoCo's interactive viewer")
    _trial_arguments(viewer)
    viewer.add_argument(
        "--speed", type=bounded_float(0.05, 100.0), default=1.0, help="playback speed (default 1)"
    )
    viewer.set_defaults(func=_view)
