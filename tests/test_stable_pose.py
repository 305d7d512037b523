"""Module 2: stable-pose algorithms (property tests, baselines, robustness)."""

from __future__ import annotations

import math
import signal

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from placebench.exceptions import InvalidChoiceError
from placebench.geometry.hull import points_in_polygon
from placebench.geometry.pose import Pose
from placebench.perception.object_model import ObjectModel, ObjectModelError
from placebench.pipeline.catalog import STABLE_POSE
from placebench.robot.names import Side
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.oracle import OracleStablePose, OracleTruth
from placebench.stable_pose.stable_pose import StablePose, StablePoseError
from placebench.stable_pose.thesis import ThesisStablePose

ALGORITHMS = ["thesis", "thesis-margin", "thesis-drop", "quasi-static", "ransac-plane", "bbox"]


def _model(mesh: trimesh.Trimesh, samples: int = 1500) -> ObjectModel:
    pts, _ = trimesh.sample.sample_surface(mesh, samples, seed=0)
    return ObjectModel.from_points(np.vstack([pts, mesh.vertices]), Side.RIGHT)


def _check_pose(pose: StablePose, model: ObjectModel) -> None:
    assert np.linalg.norm(pose.normal) == pytest.approx(1.0)
    heights = model.hull.vertices @ pose.normal + pose.offset
    assert heights.min() == pytest.approx(0.0, abs=1e-9)  # the plane supports the hull
    local = pose.support_in_tool.inverse().transform_points(pose.polygon)
    np.testing.assert_allclose(local[:, 2], 0.0, atol=1e-9)
    origin = pose.support_in_tool.position
    assert float(origin @ pose.normal + pose.offset) == pytest.approx(0.0, abs=1e-9)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(8, 40))
def test_thesis_support_is_a_hull_face_with_the_com_inside(seed: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(n, 3)) * rng.uniform(0.02, 0.1, size=3)
    try:
        model = ObjectModel.from_points(pts, Side.LEFT)
    except ObjectModelError:
        return
    poses = ThesisStablePose(relaxation=math.radians(1.0)).compute(model, GripperModel.none())
    assert poses, "a convex polyhedron always has a stable face"
    for pose in poses:
        _check_pose(pose, model)
        # A hull face plane: some facet's plane coincides with it.
        match = np.abs(model.hull.normals @ -pose.normal - 1.0) < 1e-3
        assert match.any()
        local = pose.support_in_tool.inverse().transform_points(pose.polygon)[:, :2]
        assert points_in_polygon(np.zeros((1, 2)), local)[0]


def test_a_box_rests_on_its_largest_face_first() -> None:
    box = trimesh.creation.box(extents=[0.08, 0.2, 0.05])
    box.apply_transform(trimesh.transformations.random_rotation_matrix(np.random.default_rng(1).random(3)))
    model = _model(box)
    axis = box.bounding_box_oriented.primitive.transform[:3, :3]
    thin = axis[:, int(np.argmin(box.bounding_box_oriented.primitive.extents))]
    for name in ("thesis", "thesis-margin", "thesis-drop", "quasi-static", "bbox"):
        poses = STABLE_POSE.create(name).compute(model, GripperModel.none())
        assert poses, name
        # The largest face is normal to the box's 0.05 m axis.
        assert abs(float(poses[0].normal @ thin)) > 0.99, name


def test_icosahedron_has_twenty_equivalent_faces() -> None:
    ico = trimesh.creation.icosahedron()
    model = ObjectModel.from_points(ico.vertices, Side.RIGHT)
    poses = ThesisStablePose().candidates(model, GripperModel.none(), limit=100)
    assert len(poses) == 20
    areas = [p.score for p in poses]
    assert max(areas) - min(areas) < 1e-9


@pytest.mark.parametrize("name", ALGORITHMS)
def test_every_algorithm_on_a_can(name: str) -> None:
    can = trimesh.creation.cylinder(radius=0.033, height=0.1, sections=48)
    model = _model(can)
    poses = STABLE_POSE.create(name).compute(model, GripperModel.none())
    assert poses
    if name in ("thesis", "thesis-margin", "thesis-drop", "quasi-static"):
        assert abs(float(poses[0].normal[2])) > 0.98  # on an end, not rolling on its side
    for pose in poses:
        _check_pose(pose, model)


def test_the_gripper_check_removes_faces_that_cut_the_fingers() -> None:
    box = trimesh.creation.box(extents=[0.05, 0.05, 0.05])
    model = _model(box)
    gripper = GripperModel.for_gap(0.05)
    poses = ThesisStablePose().candidates(model, gripper, limit=10)
    normals = np.array([p.normal for p in poses])
    # The pads press on the +-y faces, the palm is behind -x: those faces cannot be down.
    assert not np.any(np.abs(normals[:, 1]) > 0.9)
    assert not np.any(normals[:, 0] > 0.9)  # resting on -x would push the table into the palm
    for p in poses:
        assert gripper.spared_by(p.normal, p.offset)


def test_thesis_margin_drops_tippy_faces() -> None:
    tall = trimesh.creation.box(extents=[0.03, 0.05, 0.3])
    model = _model(tall)
    poses = STABLE_POSE.create("thesis-margin").compute(model, GripperModel.none())
    assert poses
    assert all(abs(p.normal[2]) < 0.5 for p in poses)  # not standing on a 3 x 5 cm end


def test_quasi_static_does_not_hang_with_the_com_outside(monkeypatch: pytest.MonkeyPatch) -> None:
    box = trimesh.creation.box(extents=[0.05, 0.05, 0.05])
    model = _model(box)
    import dataclasses

    outside = dataclasses.replace(model, com_area_weighted=np.array([0.5, 0.0, 0.0]))
    signal.signal(signal.SIGALRM, lambda *_: (_ for _ in ()).throw(TimeoutError("hang")))
    signal.alarm(10)
    try:
        assert STABLE_POSE.create("quasi-static").compute(outside, GripperModel.none()) == []
        # thesis keeps only faces over which the (far) CoM still projects.
        for pose in STABLE_POSE.create("thesis").compute(outside, GripperModel.none()):
            assert abs(float(pose.normal[0])) > 0.99
    finally:
        signal.alarm(0)


@pytest.mark.parametrize(
    ("points", "message"),
    [
        (np.zeros((3, 3)), "at least 4"),
        (np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0.0]]), "collinear"),
        (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]]), "coplanar"),
        (np.array([[0, 0, 0]] * 10, dtype=float), "coplanar or collinear"),
        (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, np.nan]]), "finite"),
    ],
)
def test_degenerate_inputs_are_named_errors(points: np.ndarray, message: str) -> None:
    with pytest.raises(ObjectModelError, match=message):
        ObjectModel.from_points(points, Side.RIGHT)


def test_huge_coordinates_still_work() -> None:
    box = trimesh.creation.box(extents=[0.05, 0.08, 0.02])
    box.apply_translation([1e5, -1e5, 1e5])
    poses = STABLE_POSE.create("thesis").compute(_model(box), GripperModel.none())
    assert abs(float(poses[0].normal[2])) > 0.99


def test_oracle_needs_truth_and_uses_it() -> None:
    oracle = OracleStablePose()
    box = trimesh.creation.box(extents=[0.05, 0.08, 0.02])
    model = _model(box)
    with pytest.raises(StablePoseError, match="no ground truth"):
        oracle.compute(model, GripperModel.none())
    from placebench.scene.ground_truth import StablePoseTruth

    truth = (
        StablePoseTruth(np.array([0.0, 0.0, -1.0]), np.array([1.0, 0, 0, 0]), 0.01, 0.6),
        StablePoseTruth(np.array([0.0, 0.0, 1.0]), np.array([0.0, 1, 0, 0]), 0.01, 0.4),
    )
    oracle.bind(OracleTruth(box, Pose.from_arrays(np.zeros(3)), np.zeros(3), truth))
    poses = oracle.compute(model, GripperModel.none())
    np.testing.assert_allclose(poses[0].normal, [0, 0, 1], atol=1e-9)  # pushing into the object


def test_the_oracles_plane_is_pushed_against_the_robots_model_not_the_true_mesh() -> None:
    """A scan is larger than the object: the plane must not cut the model Module 5 sets down."""
    from placebench.scene.ground_truth import StablePoseTruth

    box = trimesh.creation.box(extents=[0.05, 0.08, 0.02])
    scanned = trimesh.creation.box(extents=[0.06, 0.09, 0.03])  # the box scanned 5 mm large
    model = _model(scanned)
    truth = (StablePoseTruth(np.array([0.0, 0.0, -1.0]), np.array([1.0, 0, 0, 0]), 0.01, 1.0),)
    oracle = OracleStablePose()
    oracle.bind(OracleTruth(box, Pose.from_arrays(np.zeros(3)), np.zeros(3), truth))
    pose = oracle.compute(model, GripperModel.none())[0]
    np.testing.assert_allclose(pose.normal, [0, 0, 1], atol=1e-9)  # the true face
    heights = np.asarray(model.hull.vertices) @ pose.normal + pose.offset
    assert float(heights.min()) == pytest.approx(0.0, abs=1e-9)  # touches the model, cuts none
    assert pose.offset == pytest.approx(0.015, abs=1e-6)  # the scan's face, not the mesh's 0.01


def test_registry_knows_the_built_ins() -> None:
    assert set(STABLE_POSE.names()) >= {*ALGORITHMS, "oracle"}
    with pytest.raises(InvalidChoiceError, match="thesis"):
        STABLE_POSE.get("magic")
