"""The ``placebench`` command line.

Subcommands:
    demo: load the PR2 scene, drive the base, raise the torso, look, move an arm and work a
        gripper, printing what each step did (the main job until the suite runner lands).
    list: list the suites or the named objects.
    scene: generate one trial's scene, write its MJCF (and optionally an overview image).
    stable-pose: run the robot-free stable-pose benchmark and write its table and summary.
    version: print the package, MuJoCo and Python versions.
"""

from __future__ import annotations

import argparse
import logging
import math
import platform
import sys
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from placebench import __version__
from placebench.exceptions import PlacebenchError

if TYPE_CHECKING:
    from pathlib import Path

    from placebench.report.regression import Change
    from placebench.runner.suite_runner import Progress, RunOptions

logger = logging.getLogger("placebench")


def _demo(args: argparse.Namespace) -> int:
    from placebench.geometry.pose import PlanarPose
    from placebench.robot.driver import RobotDriver
    from placebench.robot.model import load_scene_model, scene_xml
    from placebench.sim.simulation import Simulation

    wall0 = time.perf_counter()
    model = load_scene_model()
    sim = Simulation(model)
    sim.reset("home")
    driver = RobotDriver(sim, grasp_mode=args.grasp_mode)
    print(f"Loaded {scene_xml()} : {model.nbody} bodies, {model.njnt} joints, {model.nu} actuators")

    goal = PlanarPose(args.x, args.y, args.yaw)
    r = driver.base.go_to(goal)
    print(
        f"base   : go to ({goal.x:.2f}, {goal.y:.2f}, {math.degrees(goal.yaw):.0f} deg) -> "
        f"reached={r.reached}, error {r.position_error * 1000:.1f} mm / "
        f"{math.degrees(r.yaw_error):.2f} deg in {r.duration:.1f} s"
    )
    t = driver.torso.move_to(args.torso)
    print(f"torso  : move to {args.torso:.3f} m -> {t.height:.3f} m in {t.duration:.1f} s")
    pose = driver.base.pose()
    ahead = np.array([pose.x + 1.5 * math.cos(pose.yaw), pose.y + 1.5 * math.sin(pose.yaw), 0.7])
    look = driver.head.look_at(ahead)
    print(
        f"head   : look at {np.round(ahead, 2).tolist()} -> pan {look.pan:.3f}, tilt "
        f"{look.tilt:.3f} rad, optical-axis error {math.degrees(look.axis_error):.2f} deg"
    )
    arm = driver.arm(args.side)
    before = arm.tool_pose().position
    q_goal = arm.joints.clip(arm.joint_positions() + np.array([0.3, 0.3, 0.0, 0.4, 0.0, 0.3, 0.0]))
    m = arm.move_to(q_goal, speed_scale=0.3)
    after = arm.tool_pose().position
    print(
        f"arm    : {args.side} arm moved {np.linalg.norm(after - before) * 100:.1f} cm "
        f"(tool frame {np.round(before, 3).tolist()} -> {np.round(after, 3).tolist()}), "
        f"max tracking error {math.degrees(m.max_tracking_error):.2f} deg in {m.duration:.1f} s"
    )
    g = driver.gripper(args.side)
    closed = g.close(force=40.0)
    opened = g.open()
    print(f"gripper: closed to {closed.gap * 1000:.1f} mm, opened to {opened.gap * 1000:.1f} mm")
    wall = time.perf_counter() - wall0
    print(f"done   : {sim.time:.1f} s simulated in {wall:.1f} s wall ({sim.time / wall:.0f}x real time)")
    return 0


def _list(args: argparse.Namespace) -> int:
    if args.what == "algorithms":
        from placebench.pipeline.catalog import MODEL_OBJECT, STABLE_POSE

        for registry in (MODEL_OBJECT, STABLE_POSE):
            print(f"{registry.stage}:")
            for entry in registry.entries():
                print(f"  {entry.name:16s} {entry.description}")
        return 0
    if args.what == "suites":
        from placebench.config import load_suite, suite_names

        for name in suite_names():
            cfg = load_suite(name)
            print(f"{name:12s} {cfg.trials:4d} trials  {cfg.description}")
        return 0
    from placebench.scene.generators import generator
    from placebench.scene.object_definition import named_objects

    print(f"{'name':18s} {'class':8s} {'generator':15s} {'size (mm)':18s} {'mass (g)':>8s}")
    for name, d in named_objects().items():
        assert d.generator is not None
        mesh = generator(d.generator)(d.params)
        mass = d.mass if d.mass is not None else d.density * mesh.volume
        size = " x ".join(f"{e * 1000:.0f}" for e in mesh.extents)
        print(f"{name:18s} {d.object_class.value:8s} {d.generator:15s} {size:18s} {mass * 1000:8.0f}")
    return 0


def _scene(args: argparse.Namespace) -> int:
    from pathlib import Path

    from placebench.config import load_suite
    from placebench.scene.scene_builder import START_KEYFRAME, generate_scene

    cfg = load_suite(args.suite, args.set)
    if args.trial < 0:
        print("placebench: error: --trial must be >= 0", file=sys.stderr)
        return 2
    scene = generate_scene(cfg, args.trial, args.seed, args.objects)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(scene.xml)
    t = scene.truth
    print(f"suite {t.suite} trial {t.trial} (seed {t.master_seed} -> trial seed {t.seed})")
    print(
        f"held   : {t.held_object} ({t.object_class.value if t.object_class else '-'}), "
        f"scale {t.scale:.3f}, in the {t.side.value if t.side else '-'} gripper"
    )
    for f in t.furniture:
        print(
            f"{'surface' if f.is_surface else 'non-surf'}: {f.name} at ({f.x:.2f}, {f.y:.2f}) m, "
            f"{math.hypot(f.x, f.y):.2f} m away"
        )
    print(f"clutter: {len(t.clutter)} objects (level {t.clutter_level})")
    print(f"wrote  : {out}")
    if args.image:
        from placebench.scene.render import render_overview, save_png

        data = mujoco.MjData(scene.model)
        mujoco.mj_resetDataKeyframe(scene.model, data, scene.model.key(START_KEYFRAME).id)
        mujoco.mj_forward(scene.model, data)
        save_png(render_overview(scene.model, data), args.image)
        print(f"wrote  : {args.image}")
    return 0


def _stable_pose(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from placebench.evaluation.stable_pose_benchmark import InputCondition, run_benchmark, summarize
    from placebench.pipeline.catalog import STABLE_POSE

    algorithms = [a.strip() for a in args.algo.split(",") if a.strip()]
    for a in algorithms:
        STABLE_POSE.get(a)  # unknown names fail here, before any work
    conditions = [InputCondition(c.strip()) for c in args.conditions.split(",") if c.strip()]
    objects = [o.strip() for o in args.objects.split(",")] if args.objects else None
    if objects:
        from placebench.scene.object_definition import named_object

        for o in objects:
            named_object(o)

    def progress(msg: str) -> None:
        if not args.quiet:
            print(f"  {msg}", file=sys.stderr, flush=True)

    t0 = time.perf_counter()
    table = run_benchmark(objects, algorithms, conditions, args.seed, progress)
    summary = summarize(table)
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
        f"wrote {out / 'stable_pose.parquet'} and {out / 'summary.json'} ({time.perf_counter() - t0:.0f} s)"
    )
    return 0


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


def _print_regressions(changes: Sequence[Change]) -> int:
    """Prints every regression; returns how many there are."""
    regressions = [c for c in changes if c.regression]
    for c in regressions:
        print(f"REGRESSION {c.describe()}")
    return len(regressions)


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
    from placebench.runner.trial import ImagePolicy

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
    from placebench.runner.trial import ImagePolicy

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


def _report(args: argparse.Namespace) -> int:
    from pathlib import Path

    from placebench.report.html_report import write_report

    page, changes = write_report(
        [Path(d) for d in args.results], Path(args.out), Path(args.baseline) if args.baseline else None
    )
    count = _print_regressions(changes)
    print(f"wrote {page} and {Path(args.out) / 'regressions.txt'} ({count} regressions)")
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
    return 1 if count and fail else 0


def _version(_: argparse.Namespace) -> int:
    print(f"placebench {__version__}, MuJoCo {mujoco.__version__}, Python {platform.python_version()}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``placebench`` command."""
    parser = argparse.ArgumentParser(
        prog="placebench",
        description="MuJoCo benchmark suite for robotic placing of unknown objects (PR2).",
    )
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    demo = sub.add_parser("demo", help="drive the simulated PR2 through a short demonstration")
    demo.add_argument("--x", type=float, default=1.0, help="base goal x, m (default 1.0)")
    demo.add_argument("--y", type=float, default=0.5, help="base goal y, m (default 0.5)")
    demo.add_argument("--yaw", type=float, default=0.5, help="base goal heading, rad (default 0.5)")
    demo.add_argument("--torso", type=float, default=0.25, help="torso lift, m (default 0.25)")
    demo.add_argument("--side", choices=["left", "right"], default="right", help="arm to move")
    demo.add_argument(
        "--grasp-mode",
        choices=["physical", "assisted"],
        default="physical",
        help="how closed grippers hold objects",
    )
    demo.set_defaults(func=_demo)
    lister = sub.add_parser("list", help="list suites or objects")
    lister.add_argument("what", choices=["suites", "objects", "algorithms"])
    lister.set_defaults(func=_list)
    scene = sub.add_parser("scene", help="generate one trial's scene and write its MJCF")
    scene.add_argument("--suite", required=True, help="suite name (see 'placebench list suites')")
    scene.add_argument("--trial", type=int, required=True, help="trial index, >= 0")
    scene.add_argument("--seed", type=int, default=None, help="master seed (default: the suite's)")
    scene.add_argument("--out", required=True, help="output MJCF file")
    scene.add_argument("--image", default=None, help="also render an overview PNG (needs OpenGL)")
    scene.add_argument("--objects", default=None, help="directory of user meshes to hold instead")
    scene.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a suite setting, e.g. --set clutter.levels=[4]",
    )
    scene.set_defaults(func=_scene)
    sp = sub.add_parser("stable-pose", help="run the robot-free stable-pose benchmark")
    sp.add_argument("--out", required=True, help="output directory")
    sp.add_argument("--objects", default="", help="comma-separated object names (default: all)")
    sp.add_argument(
        "--algo",
        default="thesis,thesis-margin,quasi-static,ransac-plane,bbox,oracle",
        help="comma-separated stable_pose algorithms",
    )
    sp.add_argument("--conditions", default="perfect,scan,partial", help="perfect, scan, partial")
    sp.add_argument("--seed", type=int, default=0, help="master seed")
    sp.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    sp.set_defaults(func=_stable_pose)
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
    version = sub.add_parser("version", help="print versions")
    version.set_defaults(func=_version)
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


if __name__ == "__main__":
    sys.exit(main())
