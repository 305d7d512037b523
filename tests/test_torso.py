"""The torso lift."""

from __future__ import annotations

import pytest

from placebench.exceptions import DriverError
from placebench.robot.driver import RobotDriver


def test_torso_goes_down_and_reaches_0_33(driver: RobotDriver) -> None:
    down = driver.torso.move_to(0.0)
    assert down.reached
    assert down.height == pytest.approx(0.0, abs=2e-3)
    up = driver.torso.move_to(0.33)
    assert up.reached
    assert up.height == pytest.approx(0.33, abs=2e-3)
    # The PR2's torso moves at 0.013 m/s: 0.33 m takes about 25 s.
    assert 24.0 < up.duration < 28.0


def test_torso_range_is_checked(driver: RobotDriver) -> None:
    with pytest.raises(DriverError, match=r"outside its range \[0.0, 0.33\]"):
        driver.torso.move_to(0.5)
