"""Physics-based ground-truth stable poses."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from placebench.geometry.pose import Pose
from placebench.scene import physics_world
from placebench.scene.ground_truth import compute_stable_poses, file_name, quaternion_for_normal
from placebench.scene.object_definition import ObjectClass, ObjectDefinition
from placebench.scene.physical_object import build_physical


@settings(max_examples=60, deadline=None)
@given(
    normal=arrays(float, 3, elements=st.floats(-1, 1)).filter(lambda v: np.linalg.norm(v) > 0.1),
    yaw=st.floats(-3.1, 3.1),
)
def test_quaternion_for_normal_points_the_normal_down(normal: np.ndarray, yaw: float) -> None:
    q = quaternion_for_normal(normal, yaw)
    down = Pose.from_arrays(np.zeros(3), q).rotation @ (normal / np.linalg.norm(normal))
    np.testing.assert_allclose(down, [0.0, 0.0, -1.0], atol=1e-9)


def test_a_box_has_its_six_faces() -> None:
    box = build_physical(ObjectDefinition("b", ObjectClass.SIMPLE, "box", {"x": 0.04, "y": 0.06, "z": 0.08}))
    poses = compute_stable_poses(box, np.random.default_rng(3), drops=16)
    normals = np.array([p.support_normal for p in poses])
    assert len(poses) == 6
    for axis in np.vstack([np.eye(3), -np.eye(3)]):
        assert np.max(normals @ axis) > 0.99
    assert sum(p.probability for p in poses) <= 1.0 + 1e-9


def test_a_lying_cylinder_rolls_and_is_not_stable() -> None:
    can = build_physical(
        ObjectDefinition("c", ObjectClass.SIMPLE, "cylinder", {"radius": 0.03, "height": 0.1})
    )
    poses = compute_stable_poses(can, np.random.default_rng(0), drops=8)
    assert {round(float(p.support_normal[2])) for p in poses} == {-1, 1}


def test_the_cache_file_changes_with_the_scene_s_physics_options(monkeypatch: pytest.MonkeyPatch) -> None:
    box = build_physical(ObjectDefinition("b", ObjectClass.SIMPLE, "box", {"x": 0.04, "y": 0.06, "z": 0.08}))
    now = file_name(box)
    written = physics_world._option_xml()
    other = written.replace("<option ", '<option noslip_iterations="3" ')
    assert other != written
    monkeypatch.setattr(physics_world, "_option_xml", lambda: other)
    assert file_name(box) != now  # drops under other physics are another ground truth
    relaid = written.replace("<option ", "<option\n      ").replace("\n    <flag", "<flag")
    assert relaid != written
    monkeypatch.setattr(physics_world, "_option_xml", lambda: relaid)
    assert file_name(box) == now  # the layout of scene.xml is not physics
