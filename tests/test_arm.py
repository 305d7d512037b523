"""Arm trajectory following and tool pose."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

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


def test_a_follow_stops_where_its_condition_comes_true(driver: RobotDriver) -> None:
    arm = driver.arm("left")
    q0 = arm.joint_positions()
    trajectory = JointTrajectory.through(
        np.array([q0, arm.joints.clip(q0 + 0.3)]), arm.joints.velocity_limits, 0.2
    )
    t0 = driver.sim.time
    stopped = arm.follow(trajectory, until=lambda: driver.sim.time >= t0 + 0.2)
    assert stopped.stopped
    assert not stopped.reached
    assert stopped.duration == pytest.approx(0.2, abs=0.02)  # the wait ended there
    assert trajectory.duration > 0.5  # stopped well short of its end
    finished = arm.follow(
        JointTrajectory.through(np.array([arm.joint_positions(), q0]), arm.joints.velocity_limits, 0.2),
        until=lambda: False,
    )
    assert finished.reached
    assert not finished.stopped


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


def test_the_command_leads_by_the_servos_damping_over_stiffness(driver: RobotDriver) -> None:
    m = driver.sim.model
    arm = driver.arm("right")
    for name, lead in zip(arm.joints.names, arm.joints.velocity_lead, strict=True):
        a = m.actuator(name)
        assert lead == pytest.approx(-a.biasprm[2] / a.gainprm[0])  # kv / kp, read from the MJCF
    assert arm.joints.velocity_lead[1] == pytest.approx(40.0 / 1500.0)  # shoulder lift


def _overshoot(driver: RobotDriver, kv: float | None) -> NDArray[np.float64]:
    """How far each joint swings past its goal after a fast stop (rad): shoulder lift, elbow."""
    m = driver.sim.model
    arm = driver.arm("right")
    kept = m.actuator_biasprm.copy()  # the model is the session's: put its servos back after
    if kv is not None:  # the servos as they were before they were damped
        for name in arm.joints.names:
            m.actuator(name).biasprm[2] = -kv
        arm.joints.velocity_lead[:] = 0.0
    try:
        q0 = arm.joint_positions()
        step = np.array([0.3, 0.3, 0.0, 0.3, 0.0, 0.0, 0.0])
        trajectory = JointTrajectory.through(np.stack([q0, q0 + step]), arm.joints.velocity_limits, 0.5)
        arm.follow(trajectory, wait=False)
        t0 = driver.sim.time
        past = np.zeros(7)
        while driver.sim.time - t0 < trajectory.duration + 1.0:
            driver.sim.run_for(0.002)
            if driver.sim.time - t0 > trajectory.duration:
                past = np.maximum(past, (arm.joint_positions() - q0 - step) * np.sign(step))
    finally:
        m.actuator_biasprm[:] = kept
    return past[[1, 3]]


def test_the_arm_stops_without_ringing(driver: RobotDriver) -> None:
    # The PR2's arm controllers damp (D gains 4-18); the servos here ran at a damping ratio near
    # 0.03 before, and the gripper bounced 8 mm on every slow descent of the placer.
    assert np.all(_overshoot(driver, None) < [0.025, 0.012])


def test_undamped_servos_ring_after_the_same_stop(driver: RobotDriver) -> None:
    """The check above can fail: with the servos' damping taken out (the model before), it does."""
    assert np.all(_overshoot(driver, 0.0) > [0.04, 0.015])


def test_a_blocked_arm_stops_waiting_once_at_rest(driver: RobotDriver) -> None:
    # A torque past the wrist servo's 10 N m holds the wrist at its limit: the move cannot reach
    # its goal, and the wait ends once the arm is at rest, not 2 s past the trajectory's end.
    arm = driver.arm("right")
    flex = driver.sim.model.joint("r_wrist_flex_joint").dofadr[0]
    driver.sim.data.qfrc_applied[flex] = -15.0
    q0 = arm.joint_positions()
    goal = q0.copy()
    goal[5] = -1.0
    trajectory = JointTrajectory.through(np.stack([q0, goal]), arm.joints.velocity_limits, 0.5)
    result = arm.follow(trajectory)
    assert not result.reached
    assert result.final_error > np.radians(5.0)
    assert result.duration < trajectory.duration + 1.0


def test_a_loaded_arm_that_still_creeps_is_waited_for(driver: RobotDriver) -> None:
    # With nothing holding it, the same move is reached: the rest rule never cuts a move short.
    arm = driver.arm("right")
    q0 = arm.joint_positions()
    goal = q0.copy()
    goal[5] = -1.0
    result = arm.follow(JointTrajectory.through(np.stack([q0, goal]), arm.joints.velocity_limits, 0.5))
    assert result.reached
