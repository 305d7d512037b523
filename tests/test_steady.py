"""thesis-steady: the thesis's order, with the faces that would roll moved last."""

from __future__ import annotations

import numpy as np
import trimesh

from placebench.pipeline.catalog import STABLE_POSE
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.thesis import MAX_CANDIDATES, ThesisStablePose
from placebench.stable_pose.tipping import MIN_BARRIER
from tests.test_tipping import _model


def test_a_rod_the_thesis_lays_on_its_round_side_stands_on_its_end() -> None:
    model = _model(trimesh.creation.cylinder(radius=0.015, height=0.2, sections=48))
    gripper = GripperModel.none()
    thesis = ThesisStablePose().compute(model, gripper)
    assert abs(thesis[0].normal[2]) < 0.1  # a side: it rolls
    steady = STABLE_POSE.create("thesis-steady").compute(model, gripper)
    assert abs(steady[0].normal[2]) > 0.99
    assert steady[0].score >= MIN_BARRIER
    assert len(steady) <= MAX_CANDIDATES


def test_where_no_face_rolls_the_thesis_order_stands() -> None:
    """A box: every face has a barrier, so the largest feasible face first, as in the thesis."""
    model = _model(trimesh.creation.box(extents=[0.1, 0.06, 0.04]), 0.7)
    gripper = GripperModel.none()
    thesis = ThesisStablePose().compute(model, gripper)
    steady = STABLE_POSE.create("thesis-steady").compute(model, gripper)
    assert [tuple(np.round(p.normal, 9)) for p in steady] == [tuple(np.round(p.normal, 9)) for p in thesis]
    assert all(p.score >= MIN_BARRIER for p in steady)
