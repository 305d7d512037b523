"""Head look-at points the Kinect's optical axis at targets."""

from __future__ import annotations

import math

import numpy as np
import pytest

from placebench.perception.ransac_surface import SurfaceSearchConfig
from placebench.robot.driver import RobotDriver


@pytest.mark.parametrize(
    "target",
    [(2.0, 0.0, 0.7), (1.0, 1.0, 0.5), (0.5, -0.5, 1.5), (3.0, -2.0, 0.0), (0.6, 0.0, 0.5), (1.5, 2.5, 1.8)],
)
def test_look_at_world_point_within_1_deg(driver: RobotDriver, target: tuple) -> None:
    result = driver.head.look_at(target)
    assert result.feasible
    assert result.reached
    assert math.degrees(result.axis_error) < 1.0


def test_look_at_random_points_in_front(driver: RobotDriver, rng: np.random.Generator) -> None:
    for _ in range(10):
        target = rng.uniform([0.5, -2.0, 0.0], [3.5, 2.0, 1.5])
        result = driver.head.look_at(target)
        assert result.reached, target
        assert math.degrees(result.axis_error) < 1.0, target


def test_look_at_point_in_another_frame(driver: RobotDriver) -> None:
    result = driver.head.look_at((0.05, 0.0, 0.0), frame="r_gripper_tool_frame")
    assert result.reached
    tool = driver.arm("right").tool_pose()
    target = tool.transform_points(np.array([0.05, 0.0, 0.0]))
    assert math.degrees(driver.head.axis_error(target)) < 1.0


def test_look_at_point_after_driving(driver: RobotDriver) -> None:
    from placebench.geometry.pose import PlanarPose

    driver.base.go_to(PlanarPose(1.0, -1.0, 2.0))
    result = driver.head.look_at((0.0, 1.0, 0.7))
    assert result.reached
    assert math.degrees(result.axis_error) < 1.0


def test_unreachable_look_is_flagged(driver: RobotDriver) -> None:
    result = driver.head.look_at((0.0, 0.0, 3.0))  # straight up: tilt limit -0.47 rad
    assert not result.feasible


def test_unknown_frame_lists_valid_frames(driver: RobotDriver) -> None:
    from placebench.exceptions import MissingElementError

    with pytest.raises(MissingElementError, match="r_gripper_tool_frame"):
        driver.head.look_at((1.0, 0.0, 0.0), frame="no_such_frame")


def test_the_surface_sweep_reaches_every_view(driver: RobotDriver) -> None:
    # The torso's collision box reaches to 7 mm under the pan link; before the head and torso
    # were excluded from colliding, every view of the sweep's lower row (tilt 0.9) timed out
    # against it at pan ~1.2 rad and the captures came from wherever the head had stopped.
    cfg = SurfaceSearchConfig()
    for tilt in cfg.tilts:
        for pan in cfg.pans:
            t0 = driver.sim.data.time
            assert driver.head.move_to(pan, tilt), (pan, tilt, driver.head.angles())
            assert driver.sim.data.time - t0 < 1.5
