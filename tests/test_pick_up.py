"""``recover=pick-up``'s geometry: the look at what was set down, grasps from above, the back-off."""

from __future__ import annotations

import math

import numpy as np

from placebench.geometry.pose import PlanarPose, Pose
from placebench.perception.object_model import ObjectModel
from placebench.placing.back_off import DISTANCES, back_off
from placebench.placing.placed_look import MIN_ALIGNED, PlacedLook, look_at_placed, object_cluster
from placebench.placing.top_grasp import TILTS, TIP_LOWEST, TIP_TO_TOOL, top_grasps
from placebench.robot.limits import GRIPPER_GAP_RANGE
from placebench.robot.names import Side
from tests.test_placing import HEIGHT, table


def box_surface(half: np.ndarray, centre: np.ndarray, step: float = 0.004) -> np.ndarray:
    """Points on the faces of an axis-aligned box, world frame."""
    axes = [np.arange(-h, h + 1e-9, step) for h in half]
    faces = []
    for k in range(3):
        i, j = [a for a in range(3) if a != k]
        u, v = np.meshgrid(axes[i], axes[j], indexing="ij")
        for sign in (-1.0, 1.0):
            face = np.zeros((u.size, 3))
            face[:, i], face[:, j], face[:, k] = u.ravel(), v.ravel(), sign * half[k]
            faces.append(face)
    return np.vstack(faces) + centre


# A 4 x 10 x 6 cm box (tool frame: the tool 5 cm above its top, pointing down), released so
# that it stands on the table at (0.8, 0.0).
HALF = np.array([0.02, 0.05, 0.03])
RELEASE = Pose.from_matrix(
    np.array([0.8, 0.0, HEIGHT + 2 * HALF[2] + 0.05]), np.array([[0, 0, 1.0], [0, 1.0, 0], [-1.0, 0, 0]])
)


def placed_model() -> ObjectModel:
    world = box_surface(HALF, np.array([0.8, 0.0, HEIGHT + HALF[2]]))
    return ObjectModel.from_points(RELEASE.inverse().transform_points(world), Side.RIGHT)


def seen(points: np.ndarray) -> np.ndarray:
    """What a head looking down from the robot's side (x < 0) sees: the top and the near faces."""
    centre = points.mean(axis=0)
    keep = (points[:, 2] > centre[2] + 0.001) | (points[:, 0] < centre[0] - 0.001)
    return points[keep]


def test_an_object_standing_as_planned_is_seen_so() -> None:
    model = placed_model()
    view = seen(box_surface(HALF, np.array([0.8, 0.0, HEIGHT + HALF[2]])))
    look = look_at_placed(view, table(), RELEASE, model, np.zeros((0, 3)))
    assert look.found
    assert look.as_planned
    assert abs(look.seen_top - look.expected_top) < 0.005
    assert look.off_model < 0.002


def test_an_object_that_tipped_onto_its_side_is_not() -> None:
    model = placed_model()
    lying = np.array([HALF[0], HALF[2], HALF[1]])  # turned about x: the 10 cm side down
    view = seen(box_surface(lying, np.array([0.85, 0.02, HEIGHT + lying[2]])))
    look = look_at_placed(view, table(), RELEASE, model, np.zeros((0, 3)))
    assert look.found
    assert not look.as_planned


def test_what_stood_there_before_is_not_the_object() -> None:
    near = np.array([0.8, 0.0, HEIGHT])
    clutter = box_surface(np.array([0.03, 0.03, 0.05]), np.array([0.9, 0.0, HEIGHT + 0.05]))
    obj = box_surface(HALF, np.array([0.8, 0.0, HEIGHT + HALF[2]]))
    both = np.vstack([clutter, obj])
    cluster = object_cluster(both, table(), near, clutter)
    assert len(cluster) > 0
    assert np.all(np.abs(cluster[:, 0] - 0.8) <= HALF[0] + 1e-6)
    # Nothing seen there: no cluster (it fell off).
    assert len(object_cluster(clutter, table(), near, clutter)) == 0


def test_grasps_from_above_close_across_the_narrow_side_clear_of_the_table() -> None:
    pts = box_surface(np.array([0.02, 0.06, 0.02]), np.array([0.8, 0.0, HEIGHT + 0.02]))
    plane = table().plane
    grasps = top_grasps(pts, plane, np.array([1.0, 0.0, 0.0]))
    assert grasps
    first = grasps[0]
    assert np.allclose(first.tool.rotation[:, 0], [0, 0, -1.0], atol=1e-9)  # straight down
    assert abs(abs(first.tool.rotation[0, 1]) - 1.0) < 1e-6  # closing across the 4 cm side
    assert math.isclose(first.width, 0.04, abs_tol=0.005)
    assert first.gap <= GRIPPER_GAP_RANGE[1]
    tip = first.tool.position[2] - TIP_TO_TOOL - HEIGHT
    assert TIP_LOWEST - 1e-9 <= tip <= 0.02
    assert np.allclose(first.tool.position[:2], [0.8, 0.0], atol=0.005)
    # Every grasp is a proper frame; the tilted ones lean away from the robot (+x).
    for g in grasps:
        assert np.allclose(g.tool.rotation.T @ g.tool.rotation, np.eye(3), atol=1e-9)
        assert g.tool.rotation[0, 0] >= -1e-9
    tilts = {round(math.degrees(math.acos(-g.tool.rotation[2, 0]))) for g in grasps}
    assert tilts == {round(math.degrees(t)) for t in TILTS}


def test_no_grasp_from_above_where_the_object_is_wider_than_the_gripper_every_way() -> None:
    pts = box_surface(np.array([0.06, 0.06, 0.02]), np.array([0.8, 0.0, HEIGHT + 0.02]))
    assert top_grasps(pts, table().plane, np.array([1.0, 0.0, 0.0])) == []


class _Base:
    def __init__(self) -> None:
        self.goals: list[PlanarPose] = []

    def pose(self) -> PlanarPose:
        return PlanarPose(1.0, 2.0, math.pi / 2)  # facing +y

    def go_to(self, goal: PlanarPose) -> None:
        self.goals.append(goal)


class _Robot:
    def __init__(self) -> None:
        self.base = _Base()


def test_the_base_backs_off_as_far_as_is_clear_behind_it() -> None:
    robot = _Robot()
    table_in_front = np.array([[1.0, 2.2, 0.7], [1.2, 2.3, 0.7]])  # over the base: not behind it
    assert back_off(robot, table_in_front) == DISTANCES[0]
    goal = robot.base.goals[-1]
    assert math.isclose(goal.x, 1.0, abs_tol=1e-9)
    assert math.isclose(goal.y, 2.0 - DISTANCES[0], abs_tol=1e-9)
    assert math.isclose(goal.yaw, math.pi / 2)
    # A drum 0.75 m behind: only the shortest back-off keeps the base's square clear of it.
    drum = np.array([[1.0, 1.25, 0.5]])
    assert back_off(robot, np.vstack([table_in_front, drum])) == DISTANCES[-1]
    # Right behind: it stays.
    wall = np.array([[1.0, 1.55, 0.5]])
    robot.base.goals.clear()
    assert back_off(robot, wall) == 0.0
    assert robot.base.goals == []


def test_the_alignment_of_a_small_patch_is_not_judged() -> None:
    def look(n: int, turned: float, off_plan: float = 0.003, rise: float = 0.0) -> PlacedLook:
        return PlacedLook(np.zeros((n, 3)), 0.1, 0.1 + rise, 0.002, turned, off_plan)

    assert look(MIN_ALIGNED, 0.1).as_planned
    assert not look(MIN_ALIGNED, 1.0).as_planned  # turned 57 deg to fit
    assert look(MIN_ALIGNED - 1, 1.0).as_planned  # too few points to say
    assert not look(MIN_ALIGNED - 1, 0.1, off_plan=0.08).as_planned  # rolled away
    assert not look(MIN_ALIGNED - 1, 0.1, rise=0.03).as_planned  # stands higher than the model
