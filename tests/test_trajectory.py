"""JointTrajectory validation, sampling and timing."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from placebench.exceptions import InvalidTrajectoryError
from placebench.robot.trajectory import JointTrajectory


@pytest.mark.parametrize(
    ("times", "positions", "message"),
    [
        ([0.0, 1.0], np.zeros((3, 2)), "shape"),
        ([0.5, 1.0], np.zeros((2, 2)), "start at 0"),
        ([0.0, 0.0], np.zeros((2, 2)), "strictly increasing"),
        ([0.0, 1.0], [[0.0, np.nan], [0.0, 0.0]], "finite"),
        ([], np.zeros((0, 2)), "N >= 1"),
    ],
)
def test_malformed_trajectories_are_refused(times, positions, message) -> None:
    with pytest.raises(InvalidTrajectoryError, match=message):
        JointTrajectory(np.asarray(times, float), np.asarray(positions, float))


def test_sample_interpolates_and_clamps() -> None:
    traj = JointTrajectory(np.array([0.0, 1.0, 3.0]), np.array([[0.0], [1.0], [-1.0]]))
    assert traj.sample(-1.0)[0] == 0.0
    assert traj.sample(0.5)[0] == pytest.approx(0.5)
    assert traj.sample(2.0)[0] == pytest.approx(0.0)
    assert traj.sample(10.0)[0] == -1.0
    assert traj.duration == 3.0


@settings(max_examples=50, deadline=None)
@given(
    waypoints=arrays(float, (4, 3), elements=st.floats(-3.0, 3.0)),
    scale=st.floats(0.1, 1.0),
)
def test_through_respects_velocity_limits(waypoints: np.ndarray, scale: float) -> None:
    vmax = np.array([1.0, 2.0, 0.5])
    traj = JointTrajectory.through(waypoints, vmax, scale)
    speeds = np.abs(np.diff(traj.positions, axis=0)) / np.diff(traj.times)[:, None]
    assert np.all(speeds <= vmax * scale + 1e-9)
    np.testing.assert_array_equal(traj.positions, waypoints)


def test_through_checks_its_arguments() -> None:
    with pytest.raises(InvalidTrajectoryError, match="speed_scale"):
        JointTrajectory.through(np.zeros((2, 2)), [1.0, 1.0], 0.0)
    with pytest.raises(InvalidTrajectoryError, match="velocity_limits"):
        JointTrajectory.through(np.zeros((2, 2)), [1.0], 0.5)


def test_velocity_is_each_segments_slope_and_zero_past_the_ends() -> None:
    traj = JointTrajectory(np.array([0.0, 1.0, 3.0]), np.array([[0.0, 2.0], [1.0, 2.0], [-1.0, 3.0]]))
    np.testing.assert_array_equal(traj.velocity(0.5), [1.0, 0.0])
    np.testing.assert_array_equal(traj.velocity(2.0), [-1.0, 0.5])
    np.testing.assert_array_equal(traj.velocity(-0.1), [0.0, 0.0])
    np.testing.assert_array_equal(traj.velocity(3.0), [0.0, 0.0])
    np.testing.assert_array_equal(JointTrajectory(np.array([0.0]), np.ones((1, 2))).velocity(0.0), [0.0, 0.0])


def test_state_is_sample_and_velocity_bit_for_bit() -> None:
    traj = JointTrajectory(
        np.array([0.0, 0.3, 1.0, 3.0]), np.array([[0.0, 2.0], [0.1, 2.0], [1.0, 2.5], [-1.0, 3.0]])
    )
    for t in (-0.5, 0.0, 0.1, 0.3, 0.7, 1.0, 2.9, 3.0, 4.0):
        position, velocity = traj.state(t)
        np.testing.assert_array_equal(position, traj.sample(t))
        np.testing.assert_array_equal(velocity, traj.velocity(t))


@settings(max_examples=50, deadline=None)
@given(
    waypoints=arrays(float, (4, 3), elements=st.floats(-3.0, 3.0)),
    scale=st.floats(0.1, 1.0),
    ramp=st.floats(0.01, 2.0),
)
def test_a_ramped_trajectory_follows_the_same_path_from_rest_to_rest(
    waypoints: np.ndarray, scale: float, ramp: float
) -> None:
    vmax = np.array([1.0, 2.0, 0.5])
    plain = JointTrajectory.through(waypoints, vmax, scale)
    ramped = JointTrajectory.through(waypoints, vmax, scale, ramp=ramp)
    r = min(ramp, plain.duration)
    assert ramped.duration == pytest.approx(plain.duration + r)
    # Every waypoint is a sample, so the path between them is the plain polyline.
    for q in waypoints:
        assert np.min(np.max(np.abs(ramped.positions - q), axis=1)) < 1e-9
    np.testing.assert_array_equal(ramped.positions[[0, -1]], waypoints[[0, -1]])
    speeds = np.abs(np.diff(ramped.positions, axis=0)) / np.diff(ramped.times)[:, None]
    assert np.all(speeds <= vmax * scale + 1e-9)  # never faster than the plain timing
    # From rest, to rest: the first and last segments move at a small fraction of the limits.
    if plain.duration > 0.05:
        assert np.all(speeds[0] <= vmax * scale * 0.2 + 1e-9)
        assert np.all(speeds[-1] <= vmax * scale * 0.2 + 1e-9)


def test_ramp_is_checked_and_zero_keeps_the_plain_timing() -> None:
    q = np.array([[0.0, 0.0], [1.0, 0.5]])
    np.testing.assert_array_equal(JointTrajectory.through(q, [1.0, 1.0], 0.5, ramp=0.0).times, [0.0, 2.0])
    with pytest.raises(InvalidTrajectoryError, match="ramp"):
        JointTrajectory.through(q, [1.0, 1.0], 0.5, ramp=-0.1)
