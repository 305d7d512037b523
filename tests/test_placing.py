"""Module 5's geometry: gripper poses from a stable pose, roll angles and site selection."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from placebench.geometry.footprint import roll_angles
from placebench.geometry.ransac import Plane
from placebench.perception.free_space import FreeSpaceMap
from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface
from placebench.pipeline.catalog import SITE
from placebench.placing.gripper_poses import order_rolls, placement_tool_pose, surface_frame
from placebench.placing.site_selection import SITE_SPACING, AnyReachable
from placebench.robot.limits import MAX_SITE_REACH
from placebench.robot.names import Side
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.thesis import ThesisStablePose

HEIGHT = 0.72


def box_model() -> ObjectModel:
    rng = np.random.default_rng(0)
    half = np.array([0.03, 0.05, 0.08])
    pts = rng.uniform(-half, half, size=(3000, 3))
    axis = rng.integers(0, 3, size=len(pts))
    pts[np.arange(len(pts)), axis] = np.sign(rng.uniform(-1, 1, len(pts))) * half[axis]
    # Held 5 cm ahead of the tool frame, tilted: the pose must undo the tilt.
    c, s = math.cos(0.4), math.sin(0.4)
    rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return ObjectModel.from_points(pts @ rot.T + [0.05, 0.0, 0.0], Side.RIGHT)


def table(free: np.ndarray | None = None, origin=(0.6, -0.4), size=(40, 40)) -> Surface:
    mask = np.ones(size, dtype=bool) if free is None else free
    fs = FreeSpaceMap(np.array(origin, float), 0.02, mask, np.ones(size, dtype=bool))
    xy = fs.cell_centers(np.ones(size, dtype=bool))
    pts = np.column_stack([xy, np.full(len(xy), HEIGHT)])
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    polygon = np.array([lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]])
    return Surface(Plane(np.array([0, 0, 1.0]), -HEIGHT), HEIGHT, pts, polygon, pts.mean(axis=0), fs, 0.64)


@pytest.fixture(scope="module")
def model() -> ObjectModel:
    return box_model()


def test_roll_angles_are_the_thesis_ten() -> None:
    rolls = roll_angles()
    assert len(rolls) == 10
    assert np.allclose(np.diff(rolls), 2 * math.pi / 10)
    with pytest.raises(ValueError, match=">= 1"):
        roll_angles(0)


@settings(max_examples=40, deadline=None)
@given(
    roll=st.floats(-math.pi, math.pi),
    x=st.floats(0.5, 1.2),
    y=st.floats(-0.5, 0.5),
    lift=st.floats(0.0, 0.05),
)
def test_the_tool_pose_rests_the_support_face_on_the_surface(
    roll: float, x: float, y: float, lift: float
) -> None:
    model = box_model()
    pose = ThesisStablePose().compute(model, GripperModel.none())[0]
    point = np.array([x, y, HEIGHT])
    tool = placement_tool_pose(pose, point, [0, 0, 1], roll, lift)
    world = tool.transform_points(model.points)
    # The lowest point of the object is on the surface (raised by lift) ...
    assert world[:, 2].min() == pytest.approx(HEIGHT + lift, abs=1e-6)
    # ... the support polygon is flat on it, and the CoM is above the site.
    poly = tool.transform_points(pose.polygon)
    assert np.allclose(poly[:, 2], HEIGHT + lift, atol=1e-6)
    com = tool.transform_points(pose.com)
    assert np.allclose(com[:2], point[:2], atol=1e-6)


def test_rolls_turn_about_the_normal() -> None:
    a = surface_frame([0, 0, 0], [0, 0, 1], 0.0)
    b = surface_frame([0, 0, 0], [0, 0, 1], 0.5)
    assert np.allclose(a.rotation[:, 2], b.rotation[:, 2])
    assert math.acos(np.clip(a.rotation[:, 0] @ b.rotation[:, 0], -1, 1)) == pytest.approx(0.5)


def test_roll_order_is_a_permutation_pointing_away_first(model: ObjectModel) -> None:
    pose = ThesisStablePose().compute(model, GripperModel.none())[0]
    point, up, shoulder = np.array([0.8, 0.0, HEIGHT]), np.array([0, 0, 1.0]), np.array([0.0, 0.0, 1.0])
    ordered = order_rolls(pose, point, up, roll_angles(), shoulder)
    assert sorted(ordered) == sorted(roll_angles())
    first = placement_tool_pose(pose, point, up, ordered[0]).rotation[:, 0]
    last = placement_tool_pose(pose, point, up, ordered[-1]).rotation[:, 0]
    assert first[0] > last[0]  # the first points away from the shoulder (+x), the last back


def test_any_reachable_offers_free_reachable_cells_centre_first(model: ObjectModel) -> None:
    pose = ThesisStablePose().compute(model, GripperModel.none())[0]
    free = np.ones((40, 40), dtype=bool)
    free[15:25, 15:25] = False  # something stands in the middle
    surface = table(free)
    shoulder = np.array([0.2, 0.0, 1.1])
    sites = SITE.create("any-reachable").select(surface, pose, model, shoulder)
    assert len(sites) > 0
    xy = np.array([s.position[:2] for s in sites])
    assert np.all(np.linalg.norm(xy - shoulder[:2], axis=1) < MAX_SITE_REACH)
    ij = np.floor((xy - surface.free_space.origin) / 0.02).astype(int)
    assert np.all(free[ij[:, 0], ij[:, 1]])
    assert all(s.position[2] == pytest.approx(HEIGHT) for s in sites)
    d = np.linalg.norm(xy - surface.centroid[:2], axis=1)
    assert np.all(np.diff(d) >= -1e-9)  # the fixed order: nearest the centroid first
    gaps = np.linalg.norm(xy[:, None] - xy[None], axis=2) + np.eye(len(xy))
    assert gaps.min() >= SITE_SPACING - 1e-9


def test_no_site_out_of_reach_or_on_a_full_table(model: ObjectModel) -> None:
    pose = ThesisStablePose().compute(model, GripperModel.none())[0]
    selector = AnyReachable()
    assert selector.select(table(), pose, model, np.array([-3.0, 0.0, 1.1])) == []
    assert selector.select(table(np.zeros((40, 40), bool)), pose, model, np.array([0.2, 0, 1.1])) == []


def test_the_surface_slab_is_made_once_and_each_caller_gets_its_own_copy() -> None:
    surface = table()
    first = surface.collision_mesh()
    assert first.is_watertight
    assert np.isclose(first.vertices[:, 2].max(), HEIGHT)
    assert np.isclose(first.vertices[:, 2].min(), HEIGHT - 0.04)
    first.vertices += 1.0  # a caller that moves its copy moves nobody else's
    second = surface.collision_mesh()
    assert np.isclose(second.vertices[:, 2].max(), HEIGHT)
    assert np.array_equal(second.vertices, surface.collision_mesh().vertices)
    assert np.isclose(surface.collision_mesh(0.1).vertices[:, 2].min(), HEIGHT - 0.1)
    assert "_slabs" not in repr(surface)  # the cache is no field
