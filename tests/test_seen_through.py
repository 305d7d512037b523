"""The look's free-space test: a camera that sees past where the model should stand."""

from __future__ import annotations

import numpy as np

from placebench.geometry.pose import Pose
from placebench.placing.placed_look import SEEN_THROUGH_TOLERANCE, PlacedLook, seen_through
from placebench.robot.kinect import DepthFrame
from tests.test_pick_up import box_surface

WIDTH, HEIGHT, FOCAL = 640, 480, 575.0  # the Kinect's
#: A box 10 cm on each side whose near face is 0.8 m in front of the camera, a wall at 1.2 m.
HALF = np.array([0.05, 0.05, 0.05])
CENTRE = np.array([0.0, 0.0, 0.85])
WALL = 1.2


def rays() -> np.ndarray:
    u, v = np.meshgrid(np.arange(WIDTH), np.arange(HEIGHT))
    cx, cy = (WIDTH - 1) / 2.0, (HEIGHT - 1) / 2.0
    return np.stack([(u - cx) / FOCAL, (v - cy) / FOCAL, np.ones((HEIGHT, WIDTH))], -1).reshape(-1, 3)


def frame(box: bool, occluder: bool = False, pose: Pose | None = None) -> DepthFrame:
    """A depth image of the wall, with the box's near face in front of it and an occluder nearer."""
    r = rays()
    depth = np.full(len(r), WALL)
    near = CENTRE[2] - HALF[2]
    inside = np.all(np.abs(r[:, :2] * near - CENTRE[:2]) <= HALF[:2], axis=1)
    if box:
        depth[inside] = near
    if occluder:
        depth[inside] = 0.5
    return DepthFrame(depth.reshape(HEIGHT, WIDTH), r, pose or Pose.from_arrays(np.zeros(3)), 0.0)


def points(f: DepthFrame) -> np.ndarray:
    return f.world_points()[0]


def test_a_point_projects_to_its_own_pixel_and_depth() -> None:
    f = frame(box=True)
    seen, flat = f.world_points()
    pixel, z = f.project(seen[::97])
    np.testing.assert_array_equal(pixel, flat[::97])
    np.testing.assert_allclose(z, f.depth.reshape(-1)[flat[::97]])
    pixel, _ = f.project(np.array([[0.0, 0.0, -1.0], [10.0, 0.0, 1.0]]))  # behind, outside
    np.testing.assert_array_equal(pixel, [-1, -1])


def test_a_moved_camera_projects_the_same() -> None:
    pose = Pose.from_matrix(np.array([0.3, -0.2, 1.5]), np.array([[0, 0, 1.0], [-1.0, 0, 0], [0, -1.0, 0]]))
    f = frame(box=True, pose=pose)
    seen, flat = f.world_points()
    np.testing.assert_array_equal(f.project(seen)[0], flat)


def test_a_model_where_the_object_stands_is_not_seen_through() -> None:
    model = box_surface(HALF, CENTRE)
    f = frame(box=True)
    assert seen_through(f, model, points(f)) < 0.02


def test_a_model_where_nothing_stands_is_seen_through() -> None:
    model = box_surface(HALF, CENTRE)
    f = frame(box=False)
    assert seen_through(f, model, points(f)) > 0.95


def test_what_hides_the_model_does_not_count_against_it() -> None:
    model = box_surface(HALF, CENTRE)
    f = frame(box=False, occluder=True)  # the box is gone, but something nearer hides its place
    assert seen_through(f, model, points(f)) < 0.02


def test_a_model_nearer_than_the_kinects_range_is_not_seen_through() -> None:
    # A Kinect returns nothing nearer than its range: the box's pixels have no return, and the
    # wall beside its outline is no evidence that the box is not there.
    f = frame(box=True)
    depth = np.where(f.depth < WALL, 0.0, f.depth)
    near = DepthFrame(depth, f.rays, f.camera_pose, 0.0)
    assert np.isnan(seen_through(near, box_surface(HALF, CENTRE), points(near)))  # nothing to say


def test_an_object_that_slid_a_little_is_not_seen_through() -> None:
    model = box_surface(HALF, CENTRE + np.array([0.01, 0.0, 0.0]))  # the plan 1 cm off
    f = frame(box=True)
    assert seen_through(f, model, points(f)) < 0.1


def test_a_model_out_of_view_is_not_judged() -> None:
    model = box_surface(HALF, CENTRE * -1.0)  # behind the camera
    f = frame(box=True)
    assert np.isnan(seen_through(f, model, points(f)))


def test_a_look_seen_through_is_not_as_planned() -> None:
    def look(through: float) -> PlacedLook:
        return PlacedLook(np.zeros((500, 3)), 0.1, 0.1, 0.002, 0.05, 0.003, through)

    assert look(float("nan")).as_planned  # no image: the other tests decide
    assert look(SEEN_THROUGH_TOLERANCE).as_planned
    assert not look(SEEN_THROUGH_TOLERANCE + 0.01).as_planned
