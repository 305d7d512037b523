"""The base's square on a drive: the controller's poses, the swept square against seen points, the
legs that keep its corners off what was seen, and goals whose square touches it refused."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from placebench.geometry.pose import PlanarPose
from placebench.motion.base_planner import (
    BasePathError,
    _clear_legs,
    drive_along,
    plan_base_path,
    sweeping_legs,
)
from placebench.motion.base_sweep import BASE_HALF_SIDE, SWEEP_MARGIN, leg_poses, sweep_clear
from placebench.robot.driver import RobotDriver
from placebench.robot.limits import BASE_MAX_ANGULAR_SPEED, BASE_MAX_LINEAR_SPEED
from placebench.sim.simulation import Simulation

START = PlanarPose(0.0, 0.0, 0.0)
#: 2 m straight on, turning 45 deg: the controller turns within the first 1.2 s of the 4 s drive.
GOAL = PlanarPose(2.0, 0.0, math.pi / 4)
#: A point 0.42 m beside the leg's middle: past the square's side (0.354 m with the margin), within
#: reach of a corner turned toward it (0.47 m).
BESIDE = np.array([[1.0, 0.42]])


def test_the_predicted_leg_follows_the_controllers_law() -> None:
    poses = leg_poses(START, GOAL)
    assert np.allclose(poses[0], [0.0, 0.0, 0.0])
    assert np.linalg.norm(poses[-1, :2] - [2.0, 0.0]) < 0.01
    assert abs(poses[-1, 2] - math.pi / 4) < math.radians(1.0)
    step = np.diff(poses, axis=0)
    assert np.max(np.linalg.norm(step[:, :2], axis=1)) <= BASE_MAX_LINEAR_SPEED * 0.01 + 1e-9
    assert np.max(np.abs(step[:, 2])) <= BASE_MAX_ANGULAR_SPEED * 0.01 + 1e-9
    halfway = poses[np.argmin(np.abs(poses[:, 0] - 1.0))]
    assert halfway[2] == pytest.approx(math.pi / 4, abs=0.02)  # turned long before halfway


def test_the_square_is_checked_at_its_heading() -> None:
    """A point 0.42 m away on the diagonal is inside the grown square facing along x, outside it
    turned 45 deg; straight ahead, the other way round."""
    diagonal = cKDTree(0.42 * np.array([[math.sqrt(0.5), math.sqrt(0.5)]]))
    ahead = cKDTree(np.array([[0.42, 0.0]]))
    facing, turned = np.array([[0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, math.pi / 4]])
    assert not sweep_clear(facing, diagonal)
    assert sweep_clear(turned, diagonal)
    assert sweep_clear(facing, ahead)
    assert not sweep_clear(turned, ahead)
    reach = BASE_HALF_SIDE + SWEEP_MARGIN
    assert not sweep_clear(facing, cKDTree([[reach - 1e-3, 0.0]]))
    assert sweep_clear(facing, cKDTree([[reach + 1e-3, 0.0]]))


def test_a_leg_whose_turn_sweeps_a_point_turns_where_it_is_clear() -> None:
    """Turning on the way swings a corner into the point beside the leg, and so does turning
    first; driving first and turning at the goal keeps the square's side to it."""
    tree = cKDTree(BESIDE)
    assert not sweep_clear(leg_poses(START, GOAL), tree)
    legs = _clear_legs(START, GOAL, tree)
    assert legs == [PlanarPose(2.0, 0.0, 0.0), GOAL]
    assert _clear_legs(START, GOAL, cKDTree([[1.0, 2.0]])) == [GOAL]  # nothing near: as planned


def test_a_leg_no_way_of_driving_keeps_clear_is_counted_before_anything_moves() -> None:
    """A point on the leg's line sweeps every way of driving it; a point far away, none."""
    on_the_way = np.array([[1.0, 0.0]])
    assert _clear_legs(START, GOAL, cKDTree(on_the_way)) is None
    path = [PlanarPose(1.0, 1.0, 0.0), PlanarPose(3.0, 1.0, 0.0)]  # the second leg passes (2, 1)
    assert sweeping_legs(START, path, np.array([[2.0, 1.0]])) == 1
    assert sweeping_legs(START, path, np.array([[9.0, 9.0]])) == 0
    assert sweeping_legs(START, path, np.zeros((0, 2))) == 0


class _Track:
    """A controller that records the base's pose at every tick."""

    def __init__(self, driver: RobotDriver) -> None:
        self.driver = driver
        self.poses: list[tuple[float, float, float]] = []

    def update(self, sim: object) -> None:
        p = self.driver.base.pose()
        self.poses.append((p.x, p.y, p.yaw))


def test_the_base_drives_the_clear_legs(sim: Simulation, driver: RobotDriver) -> None:
    """In the simulation: told what was seen, the base's square stays off the point; not told, the
    turn on the way swings a corner over it."""
    track = _Track(driver)
    sim.add_controller(track)  # type: ignore[arg-type]
    tree = cKDTree(BESIDE)
    assert drive_along(driver.base, [GOAL], BESIDE)
    here = driver.base.pose()
    assert here.distance_to(GOAL) < 0.02
    assert abs(here.yaw_error_to(GOAL)) < math.radians(2.0)
    assert sweep_clear(np.array(track.poses), tree, margin=0.0)
    assert drive_along(driver.base, [START])
    track.poses.clear()
    assert drive_along(driver.base, [GOAL])
    assert not sweep_clear(np.array(track.poses), tree, margin=0.0)


def test_a_goal_whose_square_touches_a_point_is_refused() -> None:
    """0.42 m from the goal on its diagonal: beyond the planner's 0.40 m circle, inside the square."""
    corner = 0.42 * np.array([[math.sqrt(0.5), math.sqrt(0.5)]]) + [3.0, 0.0]
    with pytest.raises(BasePathError, match="square"):
        plan_base_path(START, PlanarPose(3.0, 0.0, 0.0), corner, robot_radius=0.40)
    path = plan_base_path(START, PlanarPose(3.0, 0.0, math.pi / 4), corner, robot_radius=0.40)
    assert path[-1] == PlanarPose(3.0, 0.0, math.pi / 4)
