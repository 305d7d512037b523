"""tipping: candidate faces ranked by the rise of the centre of mass it takes to tip them over."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from placebench.perception.object_model import ObjectModel
from placebench.pipeline.catalog import STABLE_POSE
from placebench.robot.names import Side
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import make_pose
from placebench.stable_pose.thesis import MAX_PATCHES, ThesisStablePose
from placebench.stable_pose.tipping import MIN_BARRIER, TippingStablePose, on_a_finger, tipping_barrier


def _model(mesh: trimesh.Trimesh, turn: float = 0.0) -> ObjectModel:
    """A model of ``mesh`` (surface samples and vertices), turned by ``turn`` about (1, 2, 3)."""
    pts, _ = trimesh.sample.sample_surface(mesh, 3000, seed=0)
    rot = trimesh.transformations.rotation_matrix(turn, [1.0, 2.0, 3.0])[:3, :3]
    return ObjectModel.from_points(np.vstack([pts, mesh.vertices]) @ rot.T, Side.RIGHT)


@pytest.mark.parametrize("turn", [0.0, 0.7])
def test_a_box_face_has_the_textbook_barrier(turn: float) -> None:
    """Lying on its 10 x 6 cm face: h = 2 cm, nearest edge 3 cm: sqrt(h^2 + d^2) - h."""
    model = _model(trimesh.creation.box(extents=[0.1, 0.06, 0.04]), turn)
    rot = trimesh.transformations.rotation_matrix(turn, [1.0, 2.0, 3.0])[:3, :3]
    pose = make_pose(model.hull.vertices, rot @ [0.0, 0.0, 1.0], model.com_area_weighted, 1.0)
    assert pose is not None
    assert tipping_barrier(model.hull.vertices, pose) == pytest.approx(
        math.hypot(0.02, 0.03) - 0.02, abs=2e-4
    )


def test_an_uneven_scanned_face_keeps_its_barrier() -> None:
    """A face whose points spread by 1 mm rocks onto its edge first: the barrier is the hump after.

    Measured from the first step of the tilt, a scanned wood cube's faces read 0.0 mm (`full`
    161): the centre of mass sank 0.1 mm as the hull rocked from an inner point onto the edge.
    """
    box = trimesh.creation.box(extents=[0.05, 0.05, 0.05])
    pts, _ = trimesh.sample.sample_surface(box, 3000, seed=0)
    rng = np.random.default_rng(1)
    model = ObjectModel.from_points(pts + rng.normal(0.0, 0.001, pts.shape), Side.RIGHT)
    textbook = math.hypot(0.025, 0.025) - 0.025
    poses = ThesisStablePose().candidates(model, GripperModel.none(), limit=6)
    assert len(poses) == 6
    for pose in poses:
        assert 0.6 * textbook < tipping_barrier(model.hull.vertices, pose) < 1.1 * textbook


def test_a_round_side_has_no_barrier_and_an_end_has_one() -> None:
    rod = _model(trimesh.creation.cylinder(radius=0.015, height=0.2, sections=48))
    side = make_pose(rod.hull.vertices, np.array([1.0, 0.0, 0.0]), rod.com_area_weighted, 1.0)
    end = make_pose(rod.hull.vertices, np.array([0.0, 0.0, 1.0]), rod.com_area_weighted, 1.0)
    assert side is not None
    assert end is not None
    assert tipping_barrier(rod.hull.vertices, side) < 2e-4  # it rolls, whichever way it lies
    assert tipping_barrier(rod.hull.vertices, end) == pytest.approx(math.hypot(0.1, 0.015) - 0.1, abs=2e-4)


def test_a_rod_stands_on_its_end_where_the_thesis_lays_it_on_its_round_side() -> None:
    model = _model(trimesh.creation.cylinder(radius=0.015, height=0.2, sections=48))
    gripper = GripperModel.none()
    assert abs(ThesisStablePose().compute(model, gripper)[0].normal[2]) < 0.1  # a side: it rolls
    best = STABLE_POSE.create("tipping").compute(model, gripper)
    assert abs(best[0].normal[2]) > 0.99
    assert [p.score for p in best] == sorted((p.score for p in best), reverse=True)


def test_a_face_the_gripper_spares_comes_before_a_drop() -> None:
    """A 2 cm thin pack held across its width can stand on its long edge: no drop."""
    model = _model(trimesh.creation.box(extents=[0.08, 0.045, 0.02]))
    gripper = GripperModel.for_gap(0.045)
    best = TippingStablePose().compute(model, gripper)[0]
    assert best.score >= MIN_BARRIER
    assert abs(best.normal[2]) < 0.1  # on an edge face, not flat (which the fingers would cut)
    assert gripper.spared_by(best.normal, best.offset)


def _disc(axis: str) -> ObjectModel:
    """A short can (8 cm across, 4.5 cm high) with its axis along the tool's ``axis``."""
    disc = trimesh.creation.cylinder(radius=0.04, height=0.045, sections=48)
    about = {"x": [0.0, 1.0, 0.0], "y": [1.0, 0.0, 0.0]}[axis]
    disc.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, about))
    return _model(disc)


def test_a_disc_pinched_across_its_faces_is_not_dropped_onto_a_finger() -> None:
    """A short can held across its height: the gripper spares only its round side, which rolls.

    Its flat faces cut the fingers (2 cm) and the palm (2.75 cm), within the 3 cm of a drop, but
    each is the face a finger presses on: dropped so, the can would land on the lower finger. The
    round side is kept, in the thesis's order.
    """
    model = _disc("y")  # its axis along the tool's y, the way the fingers close
    gripper = GripperModel.for_gap(0.045)
    strict = TippingStablePose(max_drop=0.0).compute(model, gripper)
    assert strict
    assert strict[0].score < MIN_BARRIER  # the thesis's rule leaves only the rolling side
    drops = TippingStablePose().compute(model, GripperModel.none())  # what a drop would take
    assert abs(drops[0].normal[1]) > 0.99
    assert on_a_finger(drops[0])
    best = TippingStablePose().compute(model, gripper)
    assert gripper.spared_by(best[0].normal, best[0].offset)  # no drop
    thesis = ThesisStablePose().candidates(model, gripper, limit=MAX_PATCHES)
    assert [p.normal.tolist() for p in best] == [p.normal.tolist() for p in thesis]


def test_a_disc_whose_faces_no_finger_presses_on_is_dropped_flat_rather_than_rolled() -> None:
    """The same can held with its axis along the tool's x (the fingers on its rim, 4.5 cm apart)
    with a gripper whose boxes cut its flat faces: only its rolling rim is spared, and a flat face,
    not along the closing axis, is taken as a drop."""
    model = _disc("x")
    gripper = GripperModel.for_gap(0.045)
    best = TippingStablePose().compute(model, gripper)[0]
    strict = TippingStablePose(max_drop=0.0).compute(model, gripper)
    assert strict[0].score < MIN_BARRIER  # the spared faces roll
    assert not gripper.spared_by(best.normal, best.offset)  # released as a drop
    assert abs(best.normal[0]) > 0.99  # flat on a face
    assert not on_a_finger(best)
    assert best.score > 0.005
