"""``placebench demo``, ``list``, ``scene`` and ``version``: the robot, the suites and the scenes."""

from __future__ import annotations

import argparse
import math
import platform
import time
from typing import Any

import mujoco
import numpy as np

from placebench import __version__
from placebench.cli.arguments import bounded_float, bounded_int

#: How far ``demo`` drives the base, metres from the start (its room).
DEMO_RANGE = 5.0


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
        from placebench.pipeline.algorithms import Algorithms
        from placebench.pipeline.catalog import REGISTRIES, SUB_POINTS

        defaults = Algorithms().as_dict()
        parent = {sub: point for point, subs in SUB_POINTS.items() for sub in subs}
        print(f"{len(REGISTRIES)} plug-in points; choose with --algo POINT=NAME (or POINT=module:Class)")
        for registry in REGISTRIES.values():
            base = f"{registry.base.__module__}.{registry.base.__qualname__}"
            within = f", a choice of the {parent[registry.stage]} plug-in" if registry.stage in parent else ""
            print(f"{registry.stage}  (subclass {base}{within}):")
            for entry in registry.entries():
                mark = "*" if entry.name == defaults.get(registry.stage) else " "
                print(f" {mark}{entry.name:16s} {entry.description}")
        print("* the default (the thesis's method)")
        return 0
    if args.what == "stacks":
        from placebench.pipeline.stacks import load_stack, stack_names

        for name in stack_names():
            stack = load_stack(name)
            print(f"{name:14s} {stack.description}")
            print(f"{'':14s} {', '.join(stack.choices) or 'every plug-in point at its default'}")
        return 0
    if args.what == "suites":
        from placebench.config import load_suite, suite_names

        for name in suite_names():
            cfg = load_suite(name)
            print(f"{name:12s} {cfg.trials:4d} trials  {cfg.description}")
        return 0
    from placebench.scene.generators import generator
    from placebench.scene.object_definition import named_objects, real_objects
    from placebench.scene.user_objects import load_user_mesh

    print(f"{'name':28s} {'set':5s} {'class':8s} {'generator':15s} {'size (mm)':18s} {'mass (g)':>8s}")
    for set_name, library in (("named", named_objects()), ("real", real_objects())):
        for name, d in library.items():
            mesh = generator(d.generator)(d.params) if d.generator is not None else load_user_mesh(d)
            mass = d.mass if d.mass is not None else d.density * mesh.volume
            size = " x ".join(f"{e * 1000:.0f}" for e in mesh.extents)
            made = d.generator or "scan"
            print(
                f"{name:28s} {set_name:5s} {d.object_class.value:8s} {made:15s} {size:18s} {mass * 1000:8.0f}"
            )
    print("and the procedural set: a new random solid per trial, named procedural-SEED (set = 'procedural')")
    return 0


def _scene(args: argparse.Namespace) -> int:
    from dataclasses import replace
    from pathlib import Path

    from placebench.runner.run_preparation import check_objects
    from placebench.scene.layout_capacity import check_layout_capacity
    from placebench.scene.scene_builder import generate_scene
    from placebench.scene.trial_scene import START_KEYFRAME

    cfg = load_explored_suite(args)
    if args.seed is not None:
        cfg = replace(cfg, seed=args.seed)
    check_layout_capacity(cfg, f"suite {cfg.name}")
    check_objects(cfg, args.objects)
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


def load_explored_suite(args: argparse.Namespace) -> Any:
    """The suite of ``scene``: a name from tasks/ or ``--suite-file``, with ``--set`` overrides."""
    from pathlib import Path

    from placebench.config import load_suite, load_suite_file

    if args.suite_file:
        return load_suite_file(Path(args.suite_file), args.set)
    return load_suite(args.suite, args.set)


def _version(_: argparse.Namespace) -> int:
    print(f"placebench {__version__}, MuJoCo {mujoco.__version__}, Python {platform.python_version()}")
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Adds demo, list, scene and version to the ``placebench`` command's subparsers."""
    demo = sub.add_parser("demo", help="drive the simulated PR2 through a short demonstration")
    reach = bounded_float(-DEMO_RANGE, DEMO_RANGE, unit="m")
    demo.add_argument("--x", type=reach, default=1.0, help="base goal x, m, within +-5 (default 1.0)")
    demo.add_argument("--y", type=reach, default=0.5, help="base goal y, m, within +-5 (default 0.5)")
    demo.add_argument(
        "--yaw",
        type=bounded_float(-2 * math.pi, 2 * math.pi, unit="rad"),
        default=0.5,
        help="base goal heading, rad (default 0.5)",
    )
    demo.add_argument(
        "--torso", type=bounded_float(-1.0, 1.0, unit="m"), default=0.25, help="torso lift, m (default 0.25)"
    )
    demo.add_argument("--side", choices=["left", "right"], default="right", help="arm to move")
    demo.add_argument(
        "--grasp-mode",
        choices=["physical", "assisted"],
        default="physical",
        help="how closed grippers hold objects",
    )
    demo.set_defaults(func=_demo)
    lister = sub.add_parser("list", help="list suites or objects")
    lister.add_argument("what", choices=["suites", "objects", "algorithms", "stacks"])
    lister.set_defaults(func=_list)
    scene = sub.add_parser("scene", help="generate one trial's scene and write its MJCF")
    which = scene.add_mutually_exclusive_group(required=True)
    which.add_argument("--suite", help="suite name from tasks/ (see 'placebench list suites')")
    which.add_argument("--suite-file", default=None, metavar="PATH", help="a suite TOML file elsewhere")
    scene.add_argument("--trial", type=bounded_int(0), required=True, help="trial index, >= 0")
    scene.add_argument(
        "--seed", type=bounded_int(0, 2**63 - 1), default=None, help="master seed (default: the suite's)"
    )
    scene.add_argument("--out", required=True, help="output MJCF file")
    scene.add_argument("--image", default=None, help="also render an overview PNG (needs OpenGL)")
    scene.add_argument("--objects", default=None, help="directory of user meshes to hold instead")
    scene.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a suite setting, e.g. --set clutter.levels=[4] (quote values with spaces)",
    )
    scene.set_defaults(func=_scene)
    version = sub.add_parser("version", help="print versions")
    version.set_defaults(func=_version)
