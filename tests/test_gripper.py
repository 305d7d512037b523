"""Grippers hold objects while the arm moves, and release them when opened."""

from __future__ import annotations

import math

import numpy as np
import pytest

from placebench.exceptions import DriverError
from placebench.geometry.pose import quat_angle
from placebench.robot.grasp import GraspMode
from placebench.robot.limits import GRIPPER_COMMAND_RATE
from placebench.robot.names import Side
from placebench.robot.trajectory import JointTrajectory

from .conftest import HeldObject, make_held_object


def _wave_trajectory(held: HeldObject, duration: float = 10.0) -> JointTrajectory:
    arm = held.driver.arm(held.side)
    q0 = arm.joint_positions()
    sign = 1.0 if held.side is Side.RIGHT else -1.0
    mirror = np.array([sign, 1, sign, 1, sign, 1, sign])
    offsets = [
        np.zeros(7),
        np.array([0.4, 0.3, 0.3, 0.4, 1.0, 0.3, 1.5]),
        np.array([-0.3, 0.5, -0.2, 0.2, -1.0, -0.3, -1.0]),
        np.array([0.2, 0.8, 0.1, 0.6, 0.5, -0.6, 2.0]),
        np.zeros(7),
    ]
    waypoints = np.array([arm.joints.clip(q0 + mirror * o) for o in offsets])
    times = np.linspace(0.0, duration, len(waypoints))
    return JointTrajectory(times, waypoints)


def _hold_through_motion(held: HeldObject) -> tuple[float, float]:
    arm = held.driver.arm(held.side)
    ref = held.pose_in_tool()
    arm.follow(_wave_trajectory(held), wait=False)
    max_slip = 0.0
    max_turn = 0.0
    end = held.sim.time + 10.0
    while held.sim.time < end:
        held.sim.step()
        rel = held.pose_in_tool()
        max_slip = max(max_slip, float(np.linalg.norm(rel.position - ref.position)))
        max_turn = max(max_turn, quat_angle(rel.quaternion, ref.quaternion))
    return max_slip, max_turn


@pytest.mark.parametrize("side", list(Side))
@pytest.mark.parametrize(("shape", "mass"), [("box", 0.5), ("cylinder", 0.3)])
def test_physical_grasp_holds_during_arm_motion(side: Side, shape: str, mass: float) -> None:
    held = make_held_object(shape, mass, side, GraspMode.PHYSICAL)
    slip, turn = _hold_through_motion(held)
    assert slip < 0.005, f"slip {slip * 1000:.1f} mm"
    assert math.degrees(turn) < 5.0
    assert not held.driver.gripper(side).state().holding_weld
    # Opening releases it: the object falls out of the hand.
    z0 = held.pose().position[2]
    held.driver.gripper(side).open()
    held.sim.run_for(1.0)
    assert held.pose().position[2] < z0 - 0.3
    assert not held.driver.gripper(side).state().in_contact


def test_pads_hold_a_1_kg_object() -> None:
    held = make_held_object("box", 1.0, Side.RIGHT, GraspMode.PHYSICAL)
    ref = held.pose_in_tool()
    held.sim.run_for(5.0)
    assert np.linalg.norm(held.pose_in_tool().position - ref.position) < 0.005


def test_assisted_grasp_welds_and_releases() -> None:
    held = make_held_object("box", 0.5, Side.LEFT, GraspMode.ASSISTED)
    gripper = held.driver.gripper(Side.LEFT)
    assert gripper.state().holding_weld
    slip, _ = _hold_through_motion(held)
    assert slip < 0.002
    z0 = held.pose().position[2]
    state = gripper.open()
    assert not state.holding_weld
    held.sim.run_for(1.0)
    assert held.pose().position[2] < z0 - 0.3


def test_close_on_nothing_reaches_zero_gap(driver) -> None:
    gripper = driver.gripper("right")
    state = gripper.close(force=30.0)
    assert state.gap < 0.002
    assert not state.in_contact
    state = gripper.open(0.06)
    assert state.gap == pytest.approx(0.06, abs=0.002)


def test_gripper_arguments_are_checked(driver) -> None:
    gripper = driver.gripper("left")
    with pytest.raises(DriverError, match=r"grip force 0.0 N must be in \(0, 100"):
        gripper.close(force=0.0)
    with pytest.raises(DriverError, match=r"outside \[0.0, 0.09\]"):
        gripper.open(0.2)


def test_squeeze_force_is_the_commanded_force() -> None:
    held = make_held_object("box", 0.5, Side.RIGHT)
    gripper = held.driver.gripper(Side.RIGHT)
    state = gripper.close(force=40.0)
    assert state.pad_forces[0] == pytest.approx(40.0, rel=0.1)
    assert state.pad_forces[1] == pytest.approx(40.0, rel=0.1)
    assert state.gap == pytest.approx(0.05, abs=0.002)


def test_opening_moves_at_the_command_rate_without_overshoot(sim, driver) -> None:
    """Opening 4 cm to let go: the fingers do not swing past the target (a step overshot 9 mm each)."""
    gripper = driver.gripper("right")
    gripper.open(0.02)
    start, target = gripper.gap(), gripper.gap() + 0.04
    gripper.open(target, wait=False)
    t0, gaps, times = sim.time, [], []
    while sim.time < t0 + 1.0:
        sim.step()
        gaps.append(gripper.gap())
        times.append(sim.time - t0)
    gaps_a = np.asarray(gaps)
    assert gaps_a.max() < target + 0.002, f"overshoot {(gaps_a.max() - target) * 1000:.1f} mm"
    assert gaps_a[-1] == pytest.approx(target, abs=0.001)
    # Never faster than the command's rate (with the servo's lag, a little under it).
    reached = times[int(np.argmax(gaps_a > target - 0.002))]
    assert reached >= 0.9 * (target - 0.002 - start) / GRIPPER_COMMAND_RATE
    assert reached < 2.0 * (target - start) / GRIPPER_COMMAND_RATE


def test_open_waits_for_the_ramped_gap(driver) -> None:
    gripper = driver.gripper("left")
    gripper.close(force=30.0)
    state = gripper.open()
    assert state.gap == pytest.approx(0.09, abs=0.002)
