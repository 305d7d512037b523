"""The base driver reaches planar goals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from placebench.geometry.pose import PlanarPose
from placebench.robot.driver import RobotDriver


@pytest.mark.parametrize("bearing", [0.0, 1.2, -2.0, math.pi])
def test_base_reaches_goals_3_m_away(driver: RobotDriver, bearing: float) -> None:
    goal = PlanarPose(3.0 * math.cos(bearing), 3.0 * math.sin(bearing), bearing + 0.7)
    result = driver.base.go_to(goal)
    assert result.reached
    assert result.position_error < 0.02
    assert result.yaw_error < math.radians(2.0)
    pose = driver.base.pose()
    assert math.hypot(pose.x - goal.x, pose.y - goal.y) < 0.02


def test_base_speed_respects_its_limit(driver: RobotDriver) -> None:
    driver.base.go_to(PlanarPose(3.0, 0.0, 0.0), wait=False)
    speeds = []
    for _ in range(200):
        driver.sim.step()
        speeds.append(float(np.linalg.norm(driver.base.controller.velocity(driver.sim.data)[:2])))
    assert max(speeds) <= driver.base.controller.max_linear_speed * 1.05


def test_stop_holds_the_current_pose(driver: RobotDriver) -> None:
    driver.base.go_to(PlanarPose(1.0, 1.0, 0.0), wait=False)
    driver.sim.run_for(0.5)
    driver.base.stop()
    here = driver.base.pose()
    driver.sim.run_for(1.0)
    assert driver.base.pose().distance_to(here) < 0.05
