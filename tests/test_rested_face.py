"""A re-placement after a pick-up: the face the object was seen resting on comes first."""

from __future__ import annotations

import math

import numpy as np
import pytest

from placebench.config import load_suite
from placebench.geometry.pose import Pose
from placebench.pipeline.stacks import load_stack
from placebench.placing.recover import RESTED_MATCH, RESTED_RANK, rested_first
from placebench.runner.trial import run_trial
from placebench.runner.trial_spec import SUCCESS, TrialSpec
from placebench.stable_pose.stable_pose import StablePose


def _pose(normal: tuple[float, float, float], score: float) -> StablePose:
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    return StablePose(n, 0.0, np.zeros((3, 3)), np.zeros(3), score, Pose.from_arrays(np.zeros(3)))


def test_the_poses_on_the_rested_face_come_first_nearest_first() -> None:
    tilted = math.radians(10.0)
    poses = [
        _pose((0.0, 1.0, 0.0), 0.9),  # Module 2's favourite, 90 deg from the rested face
        _pose((-math.cos(tilted), math.sin(tilted), 0.0), 0.5),  # 10 deg from it
        _pose((0.0, 0.0, 1.0), 0.4),
        _pose((-1.0, 0.01, 0.0), 0.1),  # on it
    ]
    up = np.array([-2.0, 0.0, 0.0])  # any length: the surface's normal in the tool frame
    ordered = rested_first(poses, up)
    assert [p.score for p in ordered] == [0.1, 0.5, 0.9, 0.4]
    # Nothing within the match: Module 2's order stands; nor is anything reordered without a face.
    far = rested_first(poses, np.array([0.0, -1.0, 0.0]))
    assert [p.score for p in far] == [0.9, 0.5, 0.4, 0.1]
    assert rested_first(poses, None) is poses
    assert rested_first([], up) == []
    # Only Module 2's first few are moved ahead: ranked lower, it stays where Module 2 put it.
    assert rested_first(poses, up, rank=3)[0].score == 0.5
    low = [_pose((0.0, 1.0, 0.0), 0.9 - 0.1 * k) for k in range(RESTED_RANK)] + [poses[3]]
    assert rested_first(low, up) == low


def test_the_match_is_a_tight_cone() -> None:
    inside = RESTED_MATCH - math.radians(1.0)
    outside = RESTED_MATCH + math.radians(1.0)
    poses = [
        _pose((0.0, 0.0, 1.0), 0.9),
        _pose((math.sin(outside), 0.0, math.cos(outside)), 0.2),
        _pose((math.sin(inside), 0.0, math.cos(inside)), 0.1),
    ]
    ordered = rested_first(poses, np.array([0.0, 0.0, 1.0]))
    assert [p.score for p in ordered] == [0.9, 0.1, 0.2]


@pytest.mark.slow  # a whole `full` trial with a pick-up and a rescan (about 15 s)
def test_a_banana_taken_from_its_side_is_set_down_on_that_side_again() -> None:
    # `full` trial 172 (`best`): the banana tips over at its first release and is picked up from
    # above. Module 2 on the new grip's model ranked first a face 33 deg from the one it had
    # rested on; set down on it, it tipped again (`wrong_pose`, 29 deg, before stop 60).
    algorithms = load_stack("best").algorithms(())
    result = run_trial(TrialSpec(load_suite("full"), 172, 0, algorithms, stack="best"))
    row = result.row
    assert row["object"] == "banana"
    assert row["picked_up"] is True
    assert result.pipeline is not None
    assert result.pipeline.recovery is not None
    rested_on = result.pipeline.recovery.rested_on
    assert rested_on is not None
    assert math.isclose(float(np.linalg.norm(rested_on)), 1.0, abs_tol=1e-9)
    # Taken from above: the surface's normal points back along the approach (tool -x), within
    # the grasps' tilts.
    assert rested_on[0] < -math.cos(math.radians(46.0))
    assert row["outcome"] == SUCCESS, row["message"]
    assert row["rotation_deg"] < 10.0
