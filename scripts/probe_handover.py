"""Probe: can the PR2 hand its held object to the other gripper, sparing the object's bottom?

An exploration for issue 24, not a pipeline stage: it reads the scene's ground truth (the held
object's mesh and pose), which no stage may. In the trials where no true resting face of the
object is free of the fingers, a change of grasp is what would let the robot place it. For each
trial given, the holding arm takes the object to the scan's first view; candidate grasps for the
other gripper are drawn on the true mesh (tool z along the object's up, the approach in its
horizontal plane, in 16 directions and 6 heights, a slice under 8.5 cm wide, the palm 2.4 cm
above the bottom, clear of the holding gripper's boxes by 1 cm, approaching away from its
shoulder); the first that passes IK (the pre-grasp 10 cm back, then the grasp) is driven: the
other gripper opens, moves in, closes at 60 N, the holder opens and backs off 12 cm, and after
2 s the object counts as held if the new gripper's pads touch it and it is still up. Run from the
repository root::

    MUJOCO_GL=egl python scripts/probe_handover.py --suite full 9 117 143
    MUJOCO_GL=egl python scripts/probe_handover.py --suite clutter --set 'clutter.levels=[12]' 56 76

One line per trial: ``held``, ``dropped``, ``no-ik`` (no candidate passed IK) or
``no-candidate``, and the number of candidates.
"""

from __future__ import annotations

import argparse
import logging
import math
import os

import numpy as np
from numpy.typing import NDArray

from placebench.config import load_suite
from placebench.evaluation.trial_world import TrialWorld, build_trial_world
from placebench.geometry.pose import Pose
from placebench.motion.ik import ArmIK
from placebench.motion.planning_world import PlanningWorld
from placebench.perception.self_filter import RobotSelfModel
from placebench.perception.view_poses import scan_views
from placebench.robot.names import Side
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import HELD_BODY
from placebench.stable_pose.gripper_model import GripperModel

logger = logging.getLogger("probe_handover")


def _overlaps(points_in_tool: NDArray[np.float64], gripper: GripperModel, pad: float = 0.01) -> bool:
    """Whether any point lies in one of the gripper's boxes grown by ``pad`` (the gripper's frame)."""
    return any(
        bool(np.any(np.all((points_in_tool >= lo - pad) & (points_in_tool <= hi + pad), axis=1)))
        for lo, hi in gripper.boxes
    )


def _object_pose(world: TrialWorld) -> Pose:
    body = world.scene.model.body(HELD_BODY).id
    d = world.sim.data
    return Pose.from_arrays(d.xpos[body].copy(), d.xquat[body].copy())


def _grasps(world: TrialWorld, holder: Side, shoulder: NDArray[np.float64]) -> list[tuple[float, Pose]]:
    """Candidate tool poses of the other gripper (world frame) with their widths, middle heights first."""
    assert world.scene.held is not None
    vertices = np.asarray(world.scene.held.mesh.vertices)
    obj = _object_pose(world)
    held_tool = world.robot.arm(holder).tool_pose()
    held_gripper = GripperModel.for_gap(world.robot.gripper(holder).state().gap)
    zmin, zmax = float(vertices[:, 2].min()), float(vertices[:, 2].max())
    up = np.array([0.0, 0.0, 1.0])
    found: list[tuple[float, float, Pose]] = []
    for h in np.linspace(zmin + 0.03, max(zmin + 0.03, zmax - 0.015), 6):
        level = vertices[np.abs(vertices[:, 2] - h) < 0.01]
        if len(level) < 10:
            continue
        for theta in np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False):
            approach = np.array([math.cos(theta), math.sin(theta), 0.0])
            closing = np.cross(up, approach)
            x0 = float(np.min(level @ approach)) + 0.03  # fingertips 5 cm in from the near edge
            between = level[(level @ approach >= x0 - 0.055) & (level @ approach <= x0 + 0.0225)]
            if len(between) == 0:
                continue
            across = between @ closing
            width = float(np.ptp(across))
            if width > 0.085:
                continue
            centre = x0 * approach + 0.5 * (across.max() + across.min()) * closing + h * up
            tool = obj @ Pose.from_matrix(centre, np.column_stack([approach, closing, up]))
            if np.dot(tool.rotation[:, 0], tool.position - shoulder) <= 0:
                continue  # it would approach toward its own shoulder
            gripper = GripperModel.for_gap(min(width + 0.02, 0.09))
            taker_corners = tool.transform_points(gripper.corners())
            holder_corners = held_tool.transform_points(held_gripper.corners())
            if _overlaps(held_tool.inverse().transform_points(taker_corners), held_gripper):
                continue
            if _overlaps(tool.inverse().transform_points(holder_corners), gripper):
                continue
            found.append((abs(h - 0.5 * (zmin + zmax)), width, tool))
    found.sort(key=lambda c: c[0])
    return [(w, t) for _, w, t in found]


def probe(suite: str, overrides: list[str], trial: int) -> str:
    """The hand-over's result in one trial (see the module docstring)."""
    cfg = load_suite(suite, overrides)
    world = build_trial_world(generate_scene(cfg, trial, 0), cfg.robot.grasp_mode)
    robot, holder = world.robot, world.side
    taker = Side.RIGHT if holder is Side.LEFT else Side.LEFT
    rng = np.random.default_rng(0)
    self_model = RobotSelfModel()
    self_model.update(robot.joint_states())
    robot.arm(holder).move_to(scan_views(self_model, holder, robot.arm(holder).joint_positions())[0].joints)
    robot.wait(0.5)
    taker_world = PlanningWorld(robot.joint_states(), taker)
    q_taker = robot.arm(taker).joint_positions()
    grasps = _grasps(world, holder, taker_world.shoulder_position(q_taker))
    ik = ArmIK(taker_world, posture=q_taker, restarts=20)
    assert world.scene.held is not None
    name = world.scene.held.name
    for width, tool in grasps:
        pre = Pose.from_matrix(tool.position - 0.10 * tool.rotation[:, 0], tool.rotation)
        first = ik.solve(pre, q_taker, rng)
        second = ik.solve(tool, first.q, rng) if first.success else first
        if not second.success:
            continue
        robot.gripper(taker).open(min(width + 0.03, 0.09))
        robot.arm(taker).move_to(first.q, speed_scale=0.3)
        robot.arm(taker).move_to(second.q, speed_scale=0.1)
        robot.gripper(taker).close(60.0)
        robot.gripper(holder).open(0.09)
        robot.wait(0.5)
        held_tool = robot.arm(holder).tool_pose()
        back = Pose.from_matrix(held_tool.position - 0.12 * held_tool.rotation[:, 0], held_tool.rotation)
        retreat = ArmIK(PlanningWorld(robot.joint_states(), holder), restarts=10, avoid_collisions=False)
        way = retreat.solve(back, robot.arm(holder).joint_positions(), rng)
        if way.success:
            robot.arm(holder).move_to(way.q, speed_scale=0.2)
        robot.wait(2.0)
        held = robot.gripper(taker).state().in_contact and float(_object_pose(world).position[2]) > 0.5
        return f"{suite} {trial} {name}: {'held' if held else 'dropped'} ({len(grasps)} candidates)"
    return f"{suite} {trial} {name}: {'no-ik' if grasps else 'no-candidate'} ({len(grasps)} candidates)"


def main() -> None:
    """Probes each trial given on the command line."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="full")
    parser.add_argument("--set", action="append", default=[], dest="overrides", metavar="KEY=VALUE")
    parser.add_argument("trials", nargs="+", type=int)
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    for trial in args.trials:
        logger.info(probe(args.suite, args.overrides, trial))


if __name__ == "__main__":
    main()
