"""Approach ``room``: goals beside the part of a surface where the object fits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from placebench.geometry.footprint import Footprint
from placebench.geometry.pose import PlanarPose
from placebench.motion.approach import STANDOFF
from placebench.motion.room_approach import RoomApproach, nearest_edge, room_goals
from placebench.pipeline.catalog import APPROACH
from placebench.robot.limits import ROOM_MAX_DEPTH, SHOULDER_OFFSET
from placebench.robot.names import Side
from tests.test_carried_sweep import _Base
from tests.test_placing import table

HERE = PlanarPose(0.0, 0.0, 0.0)
#: A 6 cm square object grown by the 2 cm finger margin.
FOOTPRINT = Footprint(np.array([[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.03, 0.03]]), 0.02)


def test_nearest_edge_of_a_square() -> None:
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    foot, normal, depth = nearest_edge(square, np.array([[0.1, 0.5], [0.5, 0.8]]))
    assert np.allclose(foot, [[0.0, 0.5], [0.5, 1.0]])
    assert np.allclose(normal, [[-1.0, 0.0], [0.0, 1.0]])
    assert np.allclose(depth, [0.1, 0.2])


def test_on_a_clear_table_the_goal_faces_the_near_edge() -> None:
    surface = table()  # 0.8 m square from x = 0.6, y = -0.4, the robot at the origin
    goal = room_goals(surface, FOOTPRINT, HERE)[0]
    assert goal.x == pytest.approx(0.61 - STANDOFF, abs=0.02)
    assert goal.yaw == pytest.approx(0.0, abs=1e-6)


def test_a_full_near_side_sends_the_robot_round_to_the_free_far_side() -> None:
    free = np.zeros((40, 40), dtype=bool)
    free[30:, 12:28] = True  # only a patch by the middle of the far edge (x = 1.4 m) is free
    goal = room_goals(table(free), FOOTPRINT, HERE)[0]
    assert goal.x > 1.4 + STANDOFF - 0.05, goal  # beyond the far edge (x = 1.4)
    assert abs(math.remainder(goal.yaw - math.pi, 2 * math.pi)) < 1e-6  # facing back, -x


def test_no_room_within_reach_of_any_edge_gives_no_goal() -> None:
    free = np.zeros((40, 40), dtype=bool)
    free[18:22, 18:22] = True  # a small free patch in the middle, too small and too deep
    assert room_goals(table(free), FOOTPRINT, HERE) == []
    deep = np.zeros((40, 40), dtype=bool)
    deep[14:26, 14:26] = True  # room, but 0.28 m or more inside every edge
    assert ROOM_MAX_DEPTH < 0.28
    assert room_goals(table(deep), FOOTPRINT, HERE) == []


def test_the_goal_puts_the_holding_arms_shoulder_in_line_with_the_target() -> None:
    free = np.zeros((40, 40), dtype=bool)
    free[:7, 17:24] = True  # room for one place only, by the near edge at y = 0.07 m
    surface = table(free)
    centre, left, right = (
        room_goals(surface, FOOTPRINT, HERE, side)[0] for side in (None, Side.LEFT, Side.RIGHT)
    )
    # Facing +x, the left shoulder sits at +0.188 m in y: the base moves right by as much.
    assert left.y - centre.y == pytest.approx(-SHOULDER_OFFSET[1], abs=0.021)
    assert right.y - centre.y == pytest.approx(SHOULDER_OFFSET[1], abs=0.021)


def test_room_is_registered() -> None:
    assert "room" in APPROACH.names()


def test_room_within_reach_of_the_closest_point_goal_keeps_the_thesis_approach() -> None:
    from placebench.motion.approach import approach_goal
    from placebench.motion.room_approach import room_in_reach

    surface = table()
    first = approach_goal(surface, HERE)
    assert room_in_reach(surface, FOOTPRINT, first, Side.LEFT)
    free = np.zeros((40, 40), dtype=bool)
    free[30:, 12:28] = True  # room only by the far edge, 0.8 m beyond the near one
    assert not room_in_reach(table(free), FOOTPRINT, first, Side.LEFT)


#: A 30 cm square object grown by the 2 cm finger margin: fits nowhere on the patches below.
LARGE = Footprint(np.array([[-0.15, -0.15], [0.15, -0.15], [0.15, 0.15], [-0.15, 0.15]]), 0.02)


def test_room_plan_drives_for_the_next_ranked_pose_where_the_chosen_one_fits_nowhere() -> None:
    from placebench.motion.approach import approach_goal
    from placebench.motion.room_approach import room_plan

    free = np.zeros((40, 40), dtype=bool)
    free[30:, 12:28] = True  # room only by the far edge, for the small footprint alone
    surface = table(free)
    first = approach_goal(surface, HERE)
    assert room_goals(surface, LARGE, HERE, Side.LEFT) == []
    assert room_plan(surface, [LARGE], first, HERE, Side.LEFT) == []  # the chosen pose alone: stay
    goals = room_plan(surface, [LARGE, FOOTPRINT], first, HERE, Side.LEFT)
    assert goals == room_goals(surface, FOOTPRINT, HERE, Side.LEFT)
    assert goals[0].x > 1.4 + STANDOFF - 0.05  # beyond the far edge


def test_room_plan_stays_where_a_pose_fits_in_reach_before_driving_for_a_lower_one() -> None:
    from placebench.motion.approach import approach_goal
    from placebench.motion.room_approach import room_plan

    surface = table()  # clear: the small footprint fits right here
    first = approach_goal(surface, HERE)
    assert room_plan(surface, [FOOTPRINT, LARGE], first, HERE, Side.LEFT) == []
    free = np.ones((40, 40), dtype=bool)
    free[:20] = False  # the near half is full: the chosen pose fits only far away
    assert room_plan(table(free), [FOOTPRINT], first, HERE, Side.LEFT)  # drive for the chosen pose


def test_the_pipeline_hands_the_approach_the_footprints_of_the_poses_the_placer_tries() -> None:
    from placebench.pipeline.algorithms import Algorithms
    from placebench.pipeline.catalog import STABLE_POSE
    from placebench.pipeline.pipeline import Pipeline, first_context
    from placebench.stable_pose.footprint import stage_footprint
    from placebench.stable_pose.gripper_model import GripperModel
    from tests.test_placing import box_model

    model = box_model()  # 6 x 10 x 16 cm
    poses = STABLE_POSE.create("bbox").compute(model, GripperModel.none())  # every face
    assert len(poses) > 3
    placer = Pipeline(Algorithms(approach="room", site="clearance")).place
    assert placer.pose_fallbacks == 2
    context = first_context(Side.LEFT, model, poses, placer.pose_fallbacks)
    expected = [stage_footprint(model, p) for p in poses[:3]]
    assert len(context.footprints) == 3
    for got, want in zip(context.footprints, expected, strict=True):
        assert np.allclose(got.polygon, want.polygon)
        assert got.margin == want.margin
    assert first_context(Side.LEFT, model, poses, 0).alternatives == ()
    assert np.array_equal(context.carried, model.hull.vertices)  # what the drives keep clear


class _Robot:
    def __init__(self) -> None:
        self.base = _Base()  # starts at the origin, facing +x, and arrives wherever it is sent


class _Carried:
    """A carried object that would strike something standing at (1, 0) on any drive past it."""

    def clear(self, poses: np.ndarray) -> bool:
        return bool(np.all(np.hypot(poses[:, 0] - 1.0, poses[:, 1]) > 0.3))

    def clear_at(self, goal: PlanarPose) -> bool:
        return True


def test_a_goal_whose_every_way_sweeps_what_was_seen_is_passed_over_for_one_that_does_not() -> None:
    ahead, aside = PlanarPose(2.0, 0.0, 0.0), PlanarPose(0.0, 2.0, math.pi / 2)
    robot = _Robot()
    chosen = RoomApproach._drive(robot, [ahead, aside], np.zeros((0, 2)), _Carried())  # type: ignore[arg-type]
    assert chosen == aside
    assert all(abs(p.y) > 0.0 or p.x < 0.7 for p in robot.base.goals)  # it never drove past (1, 0)
    # With no other goal, it is driven to all the same (the check's margins are cautious).
    robot = _Robot()
    assert RoomApproach._drive(robot, [ahead], np.zeros((0, 2)), _Carried()) == ahead  # type: ignore[arg-type]
    assert robot.base.goals[-1] == ahead


def test_after_the_look_a_room_goal_whose_every_way_sweeps_is_not_driven_to_the_base_stays() -> None:
    """From a stand-off goal already reached, a better goal is driven to only by a clear way."""
    ahead = PlanarPose(2.0, 0.0, 0.0)  # every way there passes the thing at (1, 0)
    robot = _Robot()
    here = robot.base.pose()
    assert RoomApproach()._move_for_room(robot, [ahead], np.zeros((0, 2)), _Carried(), here) == here  # type: ignore[arg-type]
    assert robot.base.at == here  # backed out to its turning point and drove straight back in
    assert ahead not in robot.base.goals
    aside = PlanarPose(0.0, 2.0, math.pi / 2)
    robot = _Robot()
    assert RoomApproach()._move_for_room(robot, [ahead, aside], np.zeros((0, 2)), _Carried(), here) == aside  # type: ignore[arg-type]
