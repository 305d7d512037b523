"""``regrasp=handover`` in whole trials: when it hands over, and what the judge then follows."""

from __future__ import annotations

import math
from typing import Any

from placebench.config import load_suite
from placebench.outcomes import Stage
from placebench.pipeline.stacks import load_stack
from placebench.runner.trial import run_trial
from placebench.runner.trial_spec import SUCCESS, TrialResult, TrialSpec


def _trial(suite: str, index: int, *choices: str) -> TrialResult:
    algorithms = load_stack("best").algorithms(tuple(choices))
    return run_trial(TrialSpec(load_suite(suite), index, 0, algorithms, stack="best"))


def _stages(result: TrialResult) -> list[Stage]:
    assert result.pipeline is not None
    return [r.stage for r in result.pipeline.records]


def test_a_door_handle_whose_grasp_spares_no_face_is_handed_over_and_placed() -> None:
    # `surfaces` trial 119: the right gripper holds a door handle across every face it could
    # rest on (the thesis finds none; `thesis-else-drop`, `best`'s choice when this test was
    # written, would drop it onto one; with `tipping`, `best`'s choice now, the trial goes
    # another way, so the test keeps the choice it was written for).
    drop = "stable_pose=thesis-else-drop"
    kept = _trial("surfaces", 119, drop)
    result = _trial("surfaces", 119, drop, "regrasp=handover")
    row: dict[str, Any] = result.row
    assert (row["object"], row["side"]) == ("door_handle", "right")
    assert kept.row["handed_over"] is False
    assert row["handed_over"] is True
    assert result.pipeline is not None
    regrasp = result.pipeline.regrasp
    assert regrasp is not None
    assert regrasp.side.value == "left"
    # Modelled again in the new gripper, its stable poses computed there, then placed by it.
    assert _stages(result)[3:6] == [Stage.REGRASP, Stage.MODEL_OBJECT, Stage.STABLE_POSE]
    assert result.pipeline.scan is not None
    assert result.pipeline.scan.model.side.value == "left"
    assert result.pipeline.context is not None
    assert result.pipeline.context.side.value == "left"
    assert row["outcome"] == SUCCESS, row["message"]
    assert row["rotation_deg"] < 10.0
    # Both scans count in the stage's times; the judge judged the pose in the new gripper.
    assert row["sim_model_object"] > kept.row["sim_model_object"] + 5.0
    assert row["sim_regrasp"] > 1.0
    assert math.isclose(sum(row[f"support_normal_{a}"] ** 2 for a in "xyz"), 1.0, abs_tol=1e-6)


def test_a_grasp_that_spares_a_face_is_kept_and_nothing_moves() -> None:
    # `full` trial 1: a tomato soup can, held so that it can stand: the trial is `best`'s.
    kept = _trial("full", 1)
    handover = _trial("full", 1, "regrasp=handover")
    assert handover.row["handed_over"] is False
    assert handover.row["sim_regrasp"] == 0.0
    for column in ("outcome", "failure_reason", "sim_total", "final_pos_x", "final_quat_w"):
        assert handover.row.get(column) == kept.row.get(column), column
