"""thesis-drop: faces the fingers would touch are released as a short drop; the rest is the thesis."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from placebench.perception.object_model import ObjectModel
from placebench.pipeline.catalog import STABLE_POSE
from placebench.placing.candidates import release_lift
from placebench.placing.place_config import PlaceConfig
from placebench.robot.names import Side
from placebench.stable_pose.drop_release import MAX_DROP, cut_depth
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.thesis import ThesisStablePose


def _model(mesh: trimesh.Trimesh) -> ObjectModel:
    pts, _ = trimesh.sample.sample_surface(mesh, 1500, seed=0)
    return ObjectModel.from_points(np.vstack([pts, mesh.vertices]), Side.RIGHT)


def _flat_pack() -> ObjectModel:
    """A 2 cm thin pack, 8 cm along the approach (tool x), held across its 4.5 cm width (y).

    Lying flat (on +-z) puts the fingers (2.2 cm high) and the palm (4.8 cm) through the table.
    """
    return _model(trimesh.creation.box(extents=[0.08, 0.045, 0.02]))


def test_a_thin_pack_has_no_flat_thesis_face_but_drops_flat() -> None:
    model, gripper = _flat_pack(), GripperModel.for_gap(0.045)
    assert not any(abs(p.normal[2]) > 0.9 for p in ThesisStablePose().candidates(model, gripper, limit=10))
    poses = STABLE_POSE.create("thesis-drop").compute(model, gripper)
    assert poses
    best = poses[0]
    assert abs(best.normal[2]) > 0.99  # flat, on its largest face
    depth = cut_depth(gripper, best)
    assert 0.0 < depth <= MAX_DROP
    # The placer lets go that much higher, with the drop clearance (the links reach past the boxes).
    config = PlaceConfig()
    assert release_lift(config, best, gripper) == pytest.approx(config.drop_clearance + depth, abs=1e-3)
    assert config.drop_clearance > config.finger_clearance


def test_a_face_across_the_closing_axis_is_raised_by_the_opening_too() -> None:
    """Lying on a pad's face: opening moves the lower finger toward the table by half the opening."""
    model = _model(trimesh.creation.box(extents=[0.06, 0.045, 0.05]))
    gripper = GripperModel.for_gap(0.045)  # the palm, 10 cm wide, cuts a pad face's plane by 2.75 cm
    poses = STABLE_POSE.create("thesis-drop").compute(model, gripper)
    across = [p for p in poses if abs(p.normal[1]) > 0.99]
    assert across
    config = PlaceConfig()
    lift = release_lift(config, across[0], gripper)
    expected = config.drop_clearance + config.release_opening / 2 + cut_depth(gripper, across[0])
    assert lift == pytest.approx(expected, abs=1e-3)


def test_a_face_the_gripper_spares_keeps_the_thesis_release() -> None:
    model = _model(trimesh.creation.box(extents=[0.05, 0.06, 0.16]))
    gripper = GripperModel.for_gap(0.06)
    pose = ThesisStablePose().compute(model, gripper)[0]
    config = PlaceConfig()
    lowest = float(np.min(gripper.corners() @ pose.normal + pose.offset))
    assert lowest >= 0
    assert release_lift(config, pose, gripper) == max(config.release_height, config.finger_clearance - lowest)


def test_where_the_gripper_spares_a_face_the_choice_is_the_thesis() -> None:
    model = _model(trimesh.creation.box(extents=[0.05, 0.06, 0.16]))
    gripper = GripperModel.for_gap(0.06)
    thesis = ThesisStablePose().compute(model, gripper)
    drop = STABLE_POSE.create("thesis-drop").compute(model, gripper)
    assert thesis
    np.testing.assert_allclose(drop[0].normal, thesis[0].normal, atol=1e-9)
    assert cut_depth(gripper, drop[0]) == 0.0


def test_without_a_gripper_it_is_the_thesis() -> None:
    model = _flat_pack()
    thesis = ThesisStablePose().compute(model, GripperModel.none())
    drop = STABLE_POSE.create("thesis-drop").compute(model, GripperModel.none())
    assert [p.normal.tolist() for p in drop] == [p.normal.tolist() for p in thesis]


def test_else_drop_is_the_thesis_where_it_has_a_face() -> None:
    for model, gap in (
        (_model(trimesh.creation.box(extents=[0.05, 0.06, 0.16])), 0.06),
        (_flat_pack(), 0.045),
    ):
        gripper = GripperModel.for_gap(gap)
        thesis = ThesisStablePose().compute(model, gripper)
        assert thesis
        last = STABLE_POSE.create("thesis-else-drop").compute(model, gripper)
        assert [p.normal.tolist() for p in last] == [p.normal.tolist() for p in thesis]
        assert [p.offset for p in last] == [p.offset for p in thesis]


def test_else_drop_drops_only_where_the_thesis_has_no_face() -> None:
    model = _model(trimesh.creation.box(extents=[0.03, 0.045, 0.02]))  # inside the fingers
    gripper = GripperModel.for_gap(0.045)
    assert ThesisStablePose().compute(model, gripper) == []  # the trial would end no_stable_pose
    last = STABLE_POSE.create("thesis-else-drop").compute(model, gripper)
    drop = STABLE_POSE.create("thesis-drop").compute(model, gripper)
    assert last
    assert [p.normal.tolist() for p in last] == [p.normal.tolist() for p in drop]
    assert all(0.0 < cut_depth(gripper, p) <= MAX_DROP for p in last)  # each released as a drop
