"""The self-filter removes the robot from its own point clouds."""

from __future__ import annotations

import mujoco
import numpy as np

from placebench.perception.self_filter import DEFAULT_PADDING, RobotSelfModel, self_filter_mask
from placebench.robot.driver import RobotDriver
from placebench.robot.kinect import DepthCamera
from placebench.robot.kinect_noise import KinectNoise


def test_signed_distance_of_primitives(driver: RobotDriver) -> None:
    robot = RobotSelfModel()
    robot.update(driver.sensors.joint_states())
    m, d = driver.sim.model, driver.sim.data
    for name in ("r_upper_arm", "l_forearm", "r_gripper_palm", "torso", "r_shoulder_pan"):
        g = m.geom(name).id
        center = d.geom_xpos[g]
        assert robot.signed_distance(center[None])[0] < 0, name
    # 5 cm above the top of the head box.
    g = m.geom("head").id
    top = d.geom_xpos[g] + d.geom_xmat[g].reshape(3, 3) @ np.array([0, 0, m.geom_size[g][2] + 0.05])
    assert abs(robot.signed_distance(top[None])[0] - 0.05) < 1e-6


def test_the_robot_vanishes_from_its_own_view(driver: RobotDriver) -> None:
    sim = driver.sim
    # Look at the right gripper: the view is full of arm.
    driver.head.look_at(driver.arm("right").tool_pose().position)
    mujoco.mj_camlight(sim.model, sim.data)
    cam = DepthCamera(sim.model, 160, 120, noise=KinectNoise(enabled=False))
    frame, labels = cam.capture_labelled(sim.data, np.random.default_rng(0))
    pts, pix = frame.world_points()
    ids = labels.reshape(-1)[pix]
    root = sim.model.body("base_footprint").id
    on_robot = np.array([sim.model.body_rootid[sim.model.geom_bodyid[i]] == root for i in ids])
    assert on_robot.sum() > 100
    robot = RobotSelfModel()
    robot.update(driver.sensors.joint_states())
    keep = self_filter_mask(robot, pts, DEFAULT_PADDING)
    assert not keep[on_robot].any()
    assert keep[~on_robot].mean() > 0.99  # the floor stays


def test_within_is_the_signed_distance_verdict_point_for_point(driver: RobotDriver) -> None:
    """The self-filter's shortcut against its definition, on points on, near and off the robot."""
    robot = RobotSelfModel()
    robot.update(driver.sensors.joint_states())
    m, d = driver.sim.model, driver.sim.data
    rng = np.random.default_rng(7)
    centers = d.geom_xpos[robot.geoms]
    near = centers[rng.integers(len(centers), size=40_000)] + rng.normal(scale=0.08, size=(40_000, 3))
    far = rng.uniform(-2.0, 2.0, size=(5_000, 3)) + d.xpos[m.body("base_footprint").id]
    points = np.vstack([near, far])
    for padding in (0.0, DEFAULT_PADDING, 0.03):
        expected = robot.signed_distance(points) < padding
        assert 1_000 < expected.sum() < len(points) - 1_000
        np.testing.assert_array_equal(robot.within(points, padding), expected)
    kept = robot.signed_distance(points) >= DEFAULT_PADDING
    np.testing.assert_array_equal(self_filter_mask(robot, points), kept)
