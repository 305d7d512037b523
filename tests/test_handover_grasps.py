"""The other gripper's grasps for a hand-over: they free the chosen face and keep off the holder."""

from __future__ import annotations

import math

import numpy as np
import pytest

from placebench.geometry.pose import Pose
from placebench.placing.handover_grasps import (
    ABOVE_FACE,
    MAX_WIDTH,
    OPENING,
    boxes_overlap,
    grippers_overlap,
    handover_grasps,
)
from placebench.stable_pose.gripper_model import GripperModel

#: The holder's fingers close on a 6 cm bar.
HOLDER = GripperModel.for_gap(0.06)
#: The bar: 6 x 6 cm across, 20 cm long, held 3 cm from its top end, the holder's tool frame.
LOWER = np.array([-0.03, -0.03, -0.17])
UPPER = np.array([0.03, 0.03, 0.03])


def bar_points(step: float = 0.005) -> np.ndarray:
    """Points on the bar's surface, every ``step`` metres."""
    axes = [np.arange(lo, hi + 1e-9, step) for lo, hi in zip(LOWER, UPPER, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    on_side = np.any(np.isclose(grid, LOWER) | np.isclose(grid, UPPER), axis=1)
    return grid[on_side]


def test_boxes_overlap_by_separating_axes() -> None:
    box = np.array([[-0.02, -0.02, -0.02], [0.02, 0.02, 0.02]])
    here = Pose.from_arrays(np.zeros(3))
    assert boxes_overlap(box, here, box, Pose.from_arrays([0.03, 0.0, 0.0]), 0.0)
    assert not boxes_overlap(box, here, box, Pose.from_arrays([0.05, 0.0, 0.0]), 0.0)
    assert boxes_overlap(box, here, box, Pose.from_arrays([0.05, 0.0, 0.0]), 0.006)
    # Turned 45 deg about z, its edge reaches 2.83 cm toward the other box: 4.85 cm away it
    # misses it by 0.2 mm, 4.5 cm away it reaches in.
    turned = (math.cos(math.pi / 8), 0.0, 0.0, math.sin(math.pi / 8))
    assert not boxes_overlap(box, here, box, Pose.from_arrays([0.0485, 0.0, 0.0], turned), 0.0)
    assert boxes_overlap(box, here, box, Pose.from_arrays([0.045, 0.0, 0.0], turned), 0.0)


def test_a_face_the_holder_covers_is_freed_by_grasps_from_the_far_end() -> None:
    points = bar_points()
    # The bar's side y = -0.03 is one the holder's finger cuts: it cannot rest on it now.
    normal, offset = np.array([0.0, 1.0, 0.0]), 0.03
    assert not HOLDER.spared_by(normal, offset)
    grasps = handover_grasps(points, normal, offset, HOLDER)
    assert grasps
    for grasp in grasps:
        taker = GripperModel.for_gap(grasp.gap)
        assert grasp.gap == pytest.approx(min(grasp.width + OPENING, 0.09))
        r = grasp.tool.rotation
        assert np.allclose(r[:, 2], normal)  # the fingers close across the face's plane
        assert taker.spared_by(r.T @ normal, float(normal @ grasp.tool.position) + offset, ABOVE_FACE)
        assert not grippers_overlap(taker, grasp.tool, HOLDER)
        assert grasp.width <= MAX_WIDTH
        # The holder is at the top end, so the taker comes from below.
        assert r[2, 0] > 0.9
    # Straight from below it closes across the bar's 6 cm; at a slant, across more.
    straight = max(grasps, key=lambda g: g.tool.rotation[2, 0])
    assert straight.width == pytest.approx(0.06, abs=0.006)
    assert min(g.width for g in grasps) == pytest.approx(0.06, abs=0.006)
    # Nearest the centre of mass first (the points' mean when none is given).
    away = [float(np.linalg.norm(g.tool.position - points.mean(axis=0))) for g in grasps]
    assert away == sorted(away)
    com = np.array([0.0, 0.0, -0.16])  # a heavy far end: the grasps nearest it come first
    near_end = handover_grasps(points, normal, offset, HOLDER, com)
    assert near_end[0].tool.position[2] < grasps[0].tool.position[2]


def test_no_grasp_of_an_object_wider_than_the_gripper_opens() -> None:
    points = 2.0 * bar_points()  # 12 cm across: no slice fits between the fingers
    assert handover_grasps(points, np.array([0.0, 1.0, 0.0]), 0.06, HOLDER) == []
