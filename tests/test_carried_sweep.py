"""The carried object on a base drive: its outline in the base frame, checked against what was seen
at the drive's poses; a leg it would sweep through something driven at another heading; a goal
where it would stand in something passed over by the room approach."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial import cKDTree

from placebench.geometry.pose import PlanarPose, Pose
from placebench.motion.arm_sweep import ArmSweep, thinned
from placebench.motion.base_planner import _clear_legs
from placebench.motion.base_sweep import leg_poses, sweep_clear
from placebench.motion.carried_sweep import CARRIED_MARGIN, CarriedCheck, CarriedShape
from placebench.motion.room_approach import RoomApproach
from placebench.perception.self_filter import RobotSelfModel
from placebench.robot.driver import RobotDriver

#: A 10 cm cube's corners about the tool frame (tool frame, metres).
CUBE = np.array([[x, y, z] for x in (-0.05, 0.05) for y in (-0.05, 0.05) for z in (-0.05, 0.05)])
#: Where the right gripper carries it beside the base at the origin: 0.3 m ahead, 0.55 m to the right.
HELD = np.array([0.3, -0.55, 0.9])
ORIGIN = PlanarPose(0.0, 0.0, 0.0)


def carried_at(base: PlanarPose) -> Pose:
    """The tool pose carrying the cube at :data:`HELD` in the frame of a base at ``base``."""
    c, s = math.cos(base.yaw), math.sin(base.yaw)
    x, y, z = HELD
    return Pose.from_matrix([base.x + c * x - s * y, base.y + s * x + c * y, z], np.eye(3))


def test_the_outline_is_in_the_base_frame_and_the_heights_in_the_world() -> None:
    base = PlanarPose(1.0, 2.0, math.pi / 2)
    for pose in (ORIGIN, base):
        shape = CarriedShape.of(CUBE, carried_at(pose), pose)
        assert shape is not None
        assert np.allclose(shape.centre, HELD[:2])
        assert shape.radius == pytest.approx(math.sqrt(2) * 0.05)
        assert (shape.z_low, shape.z_high) == pytest.approx((0.85, 0.95))
        # The cube's front face, 0.35 m ahead of the base, grown by the margin.
        front = np.array([[0.35 + CARRIED_MARGIN - 1e-3, -0.55], [0.35 + CARRIED_MARGIN + 1e-3, -0.55]])
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        rotated = front @ np.array([[c, s], [-s, c]])  # base frame to world, rows
        world = rotated + np.array([pose.x, pose.y])
        assert shape.covers(world, pose).tolist() == [True, False]
    assert CarriedShape.of(CUBE[:2], carried_at(ORIGIN), ORIGIN) is None  # a segment spans no outline


def test_only_what_was_seen_within_the_objects_heights_is_in_its_way() -> None:
    ahead = [0.45, -0.55]
    seen = np.array([[*ahead, 0.9], [*ahead, 0.5], [*ahead, 0.97], [0.3, -0.55, 0.9]])
    check = CarriedCheck.of(CUBE, carried_at(ORIGIN), ORIGIN, seen)
    assert check is not None
    assert check.tree is not None
    # The point under the cube now is the cube's own (or where it came): dropped; below its band too.
    assert np.allclose(check.tree.data, [ahead, ahead])
    assert check.clear(np.array([[0.0, 0.0, 0.0]]))
    assert not check.clear(leg_poses(ORIGIN, PlanarPose(0.2, 0.0, 0.0)))  # driving ahead into it
    assert check.clear(leg_poses(ORIGIN, PlanarPose(-0.2, 0.0, 0.0)))  # backing away
    low = CarriedCheck.of(CUBE, carried_at(ORIGIN), ORIGIN, seen[[1]])
    assert low is not None
    assert low.tree is None
    assert low.clear(leg_poses(ORIGIN, PlanarPose(0.2, 0.0, 0.0)))


def test_a_leg_the_carried_object_would_sweep_through_something_is_driven_at_another_heading() -> None:
    """A point in the cube's way on a straight 1 m drive: turning first or last does not help (the
    heading is the same); turning on the spot to another heading, driving, and turning back does."""
    goal = PlanarPose(1.0, 0.0, 0.0)
    check = CarriedCheck.of(CUBE, carried_at(ORIGIN), ORIGIN, np.array([[0.7, -0.55, 0.9]]))
    assert check is not None
    tree = cKDTree([[5.0, 5.0]])  # nothing near the base's square
    assert not check.clear(leg_poses(ORIGIN, goal))
    legs = _clear_legs(ORIGIN, goal, tree, check)
    assert len(legs) == 3
    assert legs[-1] == goal
    assert (legs[0].x, legs[0].y) == (0.0, 0.0)
    assert (legs[1].x, legs[1].y) == (1.0, 0.0)
    assert legs[0].yaw == legs[1].yaw != 0.0
    poses = np.vstack([leg_poses(a, b) for a, b in zip([ORIGIN, *legs[:-1]], legs, strict=True)])
    assert check.clear(poses)
    assert sweep_clear(poses, tree)
    assert _clear_legs(ORIGIN, goal, tree) == [goal]  # without the check: as planned


class _Base:
    """A base that is where it is told to go."""

    def __init__(self) -> None:
        self.at = ORIGIN
        self.goals: list[PlanarPose] = []

    def pose(self) -> PlanarPose:
        return self.at

    def go_to(self, goal: PlanarPose) -> SimpleNamespace:
        self.at = goal
        self.goals.append(goal)
        return SimpleNamespace(reached=True)


def test_the_room_approach_passes_over_a_goal_where_the_carried_object_would_stand_in_something() -> None:
    """Of two goals, the one with the cube in a seen point is passed over; where it is the only
    goal, it is driven to all the same (the approach does not fail for the check's margins)."""
    check = CarriedCheck.of(CUBE, carried_at(ORIGIN), ORIGIN, np.array([[3.3, -0.55, 0.9]]))
    assert check is not None
    blocked, turned = PlanarPose(3.0, 0.0, 0.0), PlanarPose(3.0, 0.0, math.pi)  # held on the other side
    assert not check.clear_at(blocked)
    assert check.clear_at(turned)
    robot = SimpleNamespace(base=_Base())
    no_obstacles = np.zeros((0, 2))
    assert RoomApproach._drive(robot, [blocked, turned], no_obstacles, check) == turned  # type: ignore[arg-type]
    assert robot.base.at == turned
    robot = SimpleNamespace(base=_Base())
    assert RoomApproach._drive(robot, [blocked], no_obstacles, check) == blocked  # type: ignore[arg-type]
    assert robot.base.at == blocked
    robot = SimpleNamespace(base=_Base())  # a goal passed over before comes first
    assert RoomApproach._drive(robot, [blocked], no_obstacles, check, [turned]) == turned  # type: ignore[arg-type]


def test_an_arm_beyond_the_base_square_is_checked_on_a_drive(driver: RobotDriver) -> None:
    """The arms at home reach past the square's sides: a point just ahead of the outermost arm
    geom blocks a drive ahead and not one backward; points under the arms now are not obstacles."""
    states = driver.sensors.joint_states()
    probe = ArmSweep(states, np.zeros((0, 3)), CARRIED_MARGIN)
    assert len(probe.geoms), "no arm geom beyond the square at home"
    self_model = RobotSelfModel()
    self_model.update(states)
    centres = self_model.data.geom_xpos[probe.geoms]
    g = int(np.argmax(np.abs(centres[:, 1])))  # the farthest out to a side
    outer = centres[g]
    ahead = outer + np.array([0.25, 0.0, 0.0])
    sweep = ArmSweep(states, np.array([ahead, outer]), CARRIED_MARGIN)
    start = driver.base.pose()
    forward = leg_poses(start, PlanarPose(start.x + 0.4, start.y, start.yaw))
    backward = leg_poses(start, PlanarPose(start.x - 0.4, start.y, start.yaw))
    assert not sweep.clear(forward)
    assert sweep.clear(backward)  # the point at the geom itself was dropped: it is the robot's
    above = ahead + np.array([0.0, 0.0, 3.0])  # far above the arms
    assert ArmSweep(states, above[None], CARRIED_MARGIN).clear(forward)
    assert len(thinned(forward)) < len(forward)
    step = np.diff(thinned(forward), axis=0)
    assert np.all(np.linalg.norm(step[:, :2], axis=1) <= 0.02 + 0.006)
