"""Executing a planned arm path in the simulation: timing, tracking, and true collisions.

The path is timed within the PR2's joint velocity limits (:meth:`JointTrajectory.through`) and
followed by the arm driver. While it runs, contacts between the robot and anything that is not the
robot (nor a body the caller allows, such as the held object) are collected from the simulation:
a motion that hits something is reported as a collision, not hidden. (Reading the simulator's
contacts is the judge's business; the pipeline only gets the verdict.)
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from placebench.robot.arm import TrackingResult
from placebench.robot.driver import RobotDriver
from placebench.robot.names import BASE_BODY, Side
from placebench.robot.trajectory import JointTrajectory

#: Largest joint tracking error during execution counted as tracking, radians.
TRACKING_TOLERANCE = 0.1


@dataclass(frozen=True)
class ExecutionResult:
    """Outcome of executing a path.

    Attributes:
        success: Reached the end, tracked within tolerance and hit nothing.
        tracking: The arm's tracking result.
        collided_with: Names of the bodies the robot touched (empty if none).
    """

    success: bool
    tracking: TrackingResult
    collided_with: tuple[str, ...]


def execute_path(
    driver: RobotDriver,
    side: Side,
    path: ArrayLike,
    speed_scale: float = 0.5,
    allowed_bodies: Collection[str] = (),
) -> ExecutionResult:
    """Times and follows a joint path, watching for collisions of the robot with the scene."""
    arm = driver.arm(side)
    waypoints = np.asarray(path, dtype=float)
    waypoints[0] = arm.joints.clip(arm.joint_positions())
    trajectory = JointTrajectory.through(waypoints, arm.joints.velocity_limits, speed_scale)
    sim = driver.sim
    m = sim.model
    robot_root = m.body(BASE_BODY).id
    allowed = {m.body(b).id for b in allowed_bodies}
    hits: set[str] = set()
    arm.follow(trajectory, wait=False)
    end = sim.time + trajectory.duration + 2.0
    goal = trajectory.positions[-1]
    while sim.time < end:
        sim.step()
        d = sim.data
        for c in d.contact[: d.ncon]:
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            r1, r2 = int(m.body_rootid[b1]) == robot_root, int(m.body_rootid[b2]) == robot_root
            if r1 == r2:
                continue
            other = b2 if r1 else b1
            if other not in allowed:
                hits.add(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, other) or "world")
        if sim.time > end - 2.0 and np.all(np.abs(arm.joint_positions() - goal) < np.radians(0.5)):
            break
    final = float(np.max(np.abs(arm.joint_positions() - goal)))
    tracking = TrackingResult(final < np.radians(0.5), arm.controller.max_error, final, trajectory.duration)
    ok = tracking.reached and tracking.max_tracking_error < TRACKING_TOLERANCE and not hits
    return ExecutionResult(ok, tracking, tuple(sorted(hits)))
