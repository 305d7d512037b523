"""Arm trajectory following and tool pose."""

from __future__ import annotations

import numpy as np
import pytest

from placebench.exceptions import InvalidTrajectoryError
from placebench.robot.driver import RobotDriver
from placebench.robot.trajectory import JointTrajectory


def test_follow_reaches_the_last_waypoint(driver: RobotDriver) -> None:
    arm = driver.arm("right")
    q0 = arm.joint_positions()
    goal = arm.joints.clip(q0 + np.array([0.5, 0.4, 0.3, 0.5, -0.5, 0.4, 0.8]))
    result = arm.move_to(goal, speed_scale=0.3)
    assert result.reached
    assert result.final_error < np.radians(0.5)
    np.testing.assert_allclose(arm.joint_positions(), goal, atol=np.radians(0.5))


def test_tracking_error_is_small_on_a_slow_trajectory(driver: RobotDriver) -> None:
    arm = driver.arm("left")
    q0 = arm.joint_positions()
    waypoints = np.array([q0, arm.joints.clip(q0 + 0.3), q0])
    result = arm.follow(JointTrajectory.through(waypoints, arm.joints.velocity_limits, 0.2))
    assert result.reached
    assert result.max_tracking_error < np.radians(3.0)


def test_tool_pose_is_the_site(driver: RobotDriver) -> None:
    arm = driver.arm("right")
    site = driver.sim.model.site("r_gripper_tool_frame").id
    np.testing.assert_allclose(arm.tool_pose().position, driver.sim.data.site_xpos[site])
    np.testing.assert_allclose(
        arm.tool_pose().rotation, driver.sim.data.site_xmat[site].reshape(3, 3), atol=1e-9
    )


def test_trajectories_outside_limits_or_wrong_width_are_refused(driver: RobotDriver) -> None:
    arm = driver.arm("right")
    q0 = arm.joint_positions()
    bad = q0.copy()
    bad[3] = 0.5  # elbow flex upper limit is 0
    with pytest.raises(InvalidTrajectoryError, match="leave the joint limits"):
        arm.follow(JointTrajectory(np.array([0.0, 1.0]), np.stack([q0, bad])))
    with pytest.raises(InvalidTrajectoryError, match="must have 7 joints"):
        arm.follow(JointTrajectory(np.array([0.0]), np.zeros((1, 6))))


def test_left_and_right_arms_are_independent(driver: RobotDriver) -> None:
    left = driver.arm("left")
    right = driver.arm("right")
    ql = left.joint_positions()
    right.move_to(right.joints.clip(right.joint_positions() + 0.3))
    np.testing.assert_allclose(left.joint_positions(), ql, atol=np.radians(0.5))


def test_joint_states_report_every_robot_joint(driver: RobotDriver) -> None:
    states = driver.sensors.joint_states()
    assert len(states.names) == 24
    assert "r_wrist_roll_joint" in states.names
    assert states.position("torso_lift_joint") == pytest.approx(0.33, abs=1e-3)
    assert states.positions.shape == states.velocities.shape == states.efforts.shape == (24,)
