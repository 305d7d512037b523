"""The placer's execution around the thesis's algorithms: the transfer and the guarded descent.

- A held load sags the wrist by 0.01-0.02 rad, above the driver's 0.5 deg for "reached". The
  placer used to fail such a trial as ``execution_failed``; it now goes on where the arm came to
  rest within ``PlaceConfig.transfer_tolerance``.
- A load still swinging from the transfer unbalances the pads as a touch does, and the descent
  stopped there, up to 35 cm above the release, to let the object go from that height. A descent
  stopped more than ``PlaceConfig.block_height`` above the release now holds still: where the
  pads stay unbalanced it was a touch, and the object is let go there as before; where the swing
  died away it goes on down (``descent_rechecks``).

Since every move is ramped from and to rest (``robot.trajectory.SPEED_RAMP``) loads hardly swing,
and in 400 ``basic`` and ``surfaces`` trials no recheck changed an outcome; the two tests of the
rechecks below drive the arm as it was driven before (moves unramped, the scan at 0.3 of the
velocity limits: the fixture ``unramped``), which makes their trials what they were.
"""

from __future__ import annotations

import math
from functools import partial
from typing import Any

import pytest

import placebench.perception.multiview as multiview
import placebench.robot.arm as arm_module
import placebench.robot.interface as interface_module
from placebench.config import load_suite
from placebench.constants import DRIVER
from placebench.outcomes import FailureReason
from placebench.pipeline.stacks import load_stack
from placebench.placing.place_config import PlaceConfig
from placebench.robot.arm import TrackingResult
from placebench.runner.trial import run_trial
from placebench.runner.trial_spec import SUCCESS, TrialSpec


def test_a_reached_goal_or_a_rest_within_the_tolerance_goes_on() -> None:
    assert TrackingResult(True, 0.02, 0.0, 1.0).ended_within(0.0)
    assert TrackingResult(False, 0.05, 0.014, 1.0).ended_within(0.03)
    assert not TrackingResult(False, 0.05, 0.014, 1.0).ended_within(0.0)
    assert not TrackingResult(False, 0.7, 0.65, 1.0).ended_within(0.03)  # blocked on the way


def test_the_tolerance_is_above_the_drivers_reach_and_below_a_blocked_arm() -> None:
    tolerance = PlaceConfig().transfer_tolerance
    assert DRIVER.joint_position < tolerance <= math.radians(2.0)


@pytest.fixture
def unramped(monkeypatch: pytest.MonkeyPatch) -> None:
    """The driver as before the ramps: moves jump to speed, the scan runs at 0.3 of the limits."""
    monkeypatch.setattr(arm_module, "SPEED_RAMP", 0.0)
    monkeypatch.setattr(interface_module, "SPEED_RAMP", 0.0)
    monkeypatch.setattr(multiview, "MultiviewConfig", partial(multiview.MultiviewConfig, speed_scale=0.3))


def _best_trial(suite: str, index: int, *choices: str) -> dict[str, Any]:
    cfg = load_suite(suite, ["clutter.levels=[12]"] if suite == "clutter" else [])
    algorithms = load_stack("best").algorithms(tuple(choices))
    return run_trial(TrialSpec(cfg, index, 0, algorithms, stack="best")).row


@pytest.mark.slow
def test_a_bleach_bottle_that_sagged_014_rad_is_now_placed() -> None:
    """Trial 72 of ``clutter`` level 12 (``best``): the transfer ended 0.014 rad short."""
    strict = _best_trial("clutter", 72, "place=tests.plugins.scenarios:StrictTransfer")
    assert strict["failure_reason"] == FailureReason.EXECUTION_FAILED.value
    assert "error 0.014 rad" in str(strict["message"])
    now = _best_trial("clutter", 72)
    assert now["object"] == "bleach_cleanser"
    assert now["outcome"] == SUCCESS, now["message"]


def test_a_dumbbell_a_finger_caught_on_the_way_out_is_let_go_and_stays() -> None:
    """Trial 176 of ``clutter`` level 12 (``best``): a finger caught the dumbbell's end as the hand
    backed out; it was carried off on the fingers. The arm now stops, opens fully, and goes on."""
    dragged = _best_trial("clutter", 176, "place=tests.plugins.scenarios:DraggingRetreat")
    assert dragged["object"] == "dumbbell"
    assert dragged["failure_reason"] == FailureReason.NOT_RELEASED.value
    now = _best_trial("clutter", 176)
    assert now["outcome"] == SUCCESS, now["message"]


def test_a_stopped_descent_is_checked_again_only_above_the_block_height() -> None:
    cfg = PlaceConfig()
    assert cfg.descent_rechecks >= 1
    assert cfg.release_height < cfg.block_height <= 0.03


@pytest.mark.slow
@pytest.mark.usefixtures("unramped")
def test_a_sugar_box_whose_descent_stopped_in_the_air_is_now_set_down() -> None:
    """Trial 125 of ``basic`` (``best``): the descent, a joint-space swing, stopped 36 cm up.

    Since the straight-descent check (stop 59) such a swing is left out before it is made, so
    the rechecks are tested with that check off, and today's placer on the same trial.
    """
    single = _best_trial("basic", 125, "place=tests.plugins.scenarios:SwingingSingleDescent")
    assert single["descent_blocked"] is True
    assert single["failure_reason"] == FailureReason.WRONG_POSE.value
    rechecked = _best_trial("basic", 125, "place=tests.plugins.scenarios:SwingingDescent")
    assert rechecked["outcome"] == SUCCESS, rechecked["message"]
    now = _best_trial("basic", 125)
    assert now["object"] == "sugar_box"
    assert now["outcome"] == SUCCESS, now["message"]


@pytest.mark.slow
@pytest.mark.usefixtures("unramped")
def test_a_touch_high_above_the_release_is_let_go_there_as_before() -> None:
    """Trial 89 of ``surfaces`` (``best``): the hammer's head meets the cabinet's top early."""
    single = _best_trial("surfaces", 89, "place=tests.plugins.scenarios:SingleDescent")
    now = _best_trial("surfaces", 89)
    assert single["outcome"] == now["outcome"] == SUCCESS, now["message"]
    assert single["descent_blocked"] is now["descent_blocked"] is True
    for axis in "xyz":
        assert now[f"final_pos_{axis}"] == single[f"final_pos_{axis}"]
