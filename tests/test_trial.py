"""Whole trials on the ``basic`` suite: placed objects, and every failure recorded, not raised.

Each trial is deterministic (seeded from master seed 0, suite, index), so a trial index names a
fixed scene: trial 0 holds a cracker box in the left gripper, 1 a foam brick in the right, 10 a
tomato soup can in the left.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from placebench.config import load_suite
from placebench.constants import BENCHMARK_VERSION
from placebench.pipeline.algorithms import Algorithms
from placebench.robot.depth_render import gl_available
from placebench.runner.trial import run_trial
from placebench.runner.trial_spec import ERROR, FAILURE, SUCCESS, ArtifactPolicy, TrialResult, TrialSpec
from placebench.sim.recording import Recording

SCENARIOS = "tests.plugins.scenarios"


def trial(index: int, overrides: tuple[str, ...] = (), choices: tuple[str, ...] = ()) -> TrialResult:
    cfg = load_suite("basic", list(overrides))
    return run_trial(TrialSpec(cfg, index, 0, Algorithms().with_choices(choices)))


@pytest.mark.parametrize(
    ("index", "kind", "side"),
    [
        pytest.param(0, "cracker_box", "left", marks=pytest.mark.slow),  # the mug covers the left hand
        (1, "foam_brick", "right"),
        (10, "tomato_soup_can", "left"),
    ],
)
def test_boxes_and_cans_are_placed_on_the_table(index: int, kind: str, side: str) -> None:
    result = trial(index)
    row = result.row
    assert (row["object"], row["side"]) == (kind, side)
    assert row["outcome"] == SUCCESS, row.get("message")
    for metric in ("object_model", "stable_pose", "surface_detection", "base_approach", "placing"):
        assert row[metric] is True, metric
    assert row["failure_reason"] == ""
    assert row["rotation_deg"] < 10.0
    assert row["resting_on"] == result.scene.truth.surfaces[0].body  # type: ignore[union-attr]
    assert abs(row["surface_height_error"]) < 0.005
    assert row["benchmark_version"] == BENCHMARK_VERSION
    assert row["depth_backend"] == ("render" if gl_available() else "raycast")
    assert {f"intended_pos_{a}" for a in "xyz"} | {f"final_quat_{a}" for a in "wxyz"} <= set(row)
    assert math.isclose(sum(row[f"support_normal_{a}"] ** 2 for a in "xyz"), 1.0, abs_tol=1e-6)
    for stage in ("prepare", "model_object", "stable_pose", "find_surface", "approach", "place"):
        assert row[f"time_{stage}"] >= 0.0
        assert row[f"sim_{stage}"] >= 0.0


def test_a_mug_is_placed() -> None:
    row = trial(1, ("objects.set='named'", "objects.names=['mug']")).row
    assert row["object"] == "mug"
    assert row["side"] == "left"  # with trial 1's foam brick in the right hand: both grippers place
    assert row["object_class"] == "complex"
    assert row["outcome"] == SUCCESS, row.get("message")


def test_no_surface_in_the_room() -> None:
    row = trial(0, ("surfaces.count=[0, 0]",)).row
    assert (row["outcome"], row["failure_stage"], row["failure_reason"]) == (
        FAILURE,
        "find_surface",
        "surface_not_found",
    )
    assert row["surface_detection"] is True  # "none found" where none exists is a correct detection
    assert "surface_height_error" not in row
    assert row["placing"] is False


def test_a_table_out_of_reach() -> None:
    row = trial(0, ("surfaces.distance=[2.2, 2.4]",), (f"approach={SCENARIOS}:StayPut",)).row
    assert (row["failure_stage"], row["failure_reason"]) == ("place", "no_site")
    assert row["algo_approach"] == f"{SCENARIOS}:StayPut"


def test_an_object_the_gripper_drops() -> None:
    row = trial(0, choices=(f"model_object={SCENARIOS}:ClumsyModeller",)).row
    assert (row["failure_stage"], row["failure_reason"]) == ("model_object", "dropped_in_transit")
    assert "way back from the scan" in row["message"]


def test_an_object_lost_during_the_search_is_the_search_s_failure() -> None:
    row = trial(0, choices=(f"find_surface={SCENARIOS}:ClumsyFinder",)).row
    assert (row["failure_stage"], row["failure_reason"]) == ("find_surface", "dropped_in_transit")
    assert "surface search" in row["message"]
    assert row["surface_detection"] is True  # the search found the table; the hand is what failed
    assert row["placing"] is False
    assert "base_approach" not in row  # the drive never started


def test_a_stage_failed_after_its_product_was_judged_has_one_end_in_the_recording(tmp_path: Path) -> None:
    cfg = load_suite("basic")
    algorithms = Algorithms().with_choices((f"find_surface={SCENARIOS}:ClumsyFinder",))
    spec = TrialSpec(cfg, 0, 0, algorithms, record=ArtifactPolicy.ALL, run_dir=str(tmp_path))
    row = run_trial(spec).row
    events = Recording.load(tmp_path / row["recording"]).events
    ends = [e for e in events if e.label == "find_surface end"]
    assert len(ends) == 1  # not an ok end from the judge and a failed one after the grip check
    assert ends[0].facts["ok"] is False
    assert ends[0].facts["failure"] == "dropped_in_transit"
    assert "surface_height_m" in ends[0].facts  # what the search found stays with it
    assert [e.label for e in events if e.label.endswith(" end")][-1] == "find_surface end"


def test_an_object_lost_during_the_drive_is_the_drive_s_failure() -> None:
    row = trial(0, choices=(f"approach={SCENARIOS}:ClumsyApproach",)).row
    assert (row["failure_stage"], row["failure_reason"]) == ("approach", "dropped_in_transit")
    assert "drive" in row["message"]
    assert row["base_approach"] is True  # the base reached its goal
    assert row["placing"] is False


def test_a_pose_that_topples() -> None:
    row = trial(0, choices=(f"stable_pose={SCENARIOS}:ToppledPose",)).row
    assert row["stable_pose"] is False  # the robot-free check sees it too
    assert (row["outcome"], row["failure_stage"], row["failure_reason"]) == (FAILURE, "place", "wrong_pose")
    assert row["rotation_deg"] > 10.0


def test_a_plug_in_that_raises_is_an_error_row() -> None:
    row = trial(0, choices=(f"stable_pose={SCENARIOS}:BrokenPose",)).row
    assert (row["outcome"], row["failure_stage"], row["failure_reason"]) == (ERROR, "stable_pose", "error")
    assert "this plug-in has a bug" in row["message"]


def test_a_custom_stable_pose_plug_in_is_used_by_name() -> None:
    result = trial(0, choices=("stable_pose=tests.plugins.my_poses:LowestCom",))
    assert result.row["algo_stable_pose"] == "tests.plugins.my_poses:LowestCom"
    assert result.pipeline is not None
    assert result.pipeline.pose is not None
    assert result.pipeline.pose.score < 0  # LowestCom's score: minus the CoM height (thesis: > 0)
    assert result.row["outcome"] == SUCCESS, result.row.get("message")
