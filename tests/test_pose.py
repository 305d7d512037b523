"""Poses and angles."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from placebench.geometry.pose import PlanarPose, Pose, quat_angle, wrap_angle

vec3 = arrays(float, 3, elements=st.floats(-5.0, 5.0))
quat = arrays(float, 4, elements=st.floats(-1.0, 1.0)).filter(lambda q: np.linalg.norm(q) > 0.1)


@settings(max_examples=100, deadline=None)
@given(p=vec3, q=quat, pts=arrays(float, (5, 3), elements=st.floats(-2.0, 2.0)))
def test_inverse_undoes_the_transform(p, q, pts) -> None:
    pose = Pose.from_arrays(p, q)
    back = pose.inverse().transform_points(pose.transform_points(pts))
    np.testing.assert_allclose(back, pts, atol=1e-9)
    ident = pose @ pose.inverse()
    np.testing.assert_allclose(ident.position, 0.0, atol=1e-9)
    assert quat_angle(ident.quaternion, [1, 0, 0, 0]) < 1e-6


@settings(max_examples=100, deadline=None)
@given(p1=vec3, q1=quat, p2=vec3, q2=quat, pt=vec3)
def test_composition_matches_sequential_transforms(p1, q1, p2, q2, pt) -> None:
    a = Pose.from_arrays(p1, q1)
    b = Pose.from_arrays(p2, q2)
    np.testing.assert_allclose(
        (a @ b).transform_points(pt), a.transform_points(b.transform_points(pt)), atol=1e-9
    )


@settings(max_examples=100, deadline=None)
@given(angle=st.floats(-100.0, 100.0))
def test_wrap_angle_range(angle: float) -> None:
    w = wrap_angle(angle)
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(angle), abs_tol=1e-9)


def test_quat_angle_of_a_known_rotation() -> None:
    half = math.radians(30) / 2
    angle = quat_angle([1, 0, 0, 0], [math.cos(half), 0, 0, math.sin(half)])
    assert math.isclose(math.degrees(angle), 30.0, rel_tol=1e-9)


def test_planar_pose_errors() -> None:
    a = PlanarPose(0.0, 0.0, 3.0)
    b = PlanarPose(3.0, 4.0, -3.0)
    assert a.distance_to(b) == 5.0
    assert abs(a.yaw_error_to(b) - (2 * math.pi - 6.0)) < 1e-12


def test_a_planar_pose_takes_world_points_into_its_frame() -> None:
    base = PlanarPose(1.0, 2.0, math.pi / 2)  # facing +y
    xy = np.array([[1.0, 3.0], [0.0, 2.0], [1.0, 2.0]])  # ahead, to the left (world -x), at it
    assert np.allclose(base.to_local(xy), [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    assert base.to_local(np.zeros((0, 2))).shape == (0, 2)
