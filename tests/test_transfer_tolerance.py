"""A transfer that ends at rest a hair short of the pre-place pose goes on to the descent.

A held load sags the wrist by 0.01-0.02 rad, above the driver's 0.5 deg for "reached". The placer
used to fail such a trial as ``execution_failed``; it now goes on where the arm came within
``PlaceConfig.transfer_tolerance``.
"""

from __future__ import annotations

import math

import pytest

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


def _clutter_trial(index: int, *choices: str) -> dict[str, object]:
    suite = load_suite("clutter", ["clutter.levels=[12]"])
    algorithms = load_stack("best").algorithms(tuple(choices))
    return run_trial(TrialSpec(suite, index, 0, algorithms, stack="best")).row


@pytest.mark.slow
def test_a_bleach_bottle_that_sagged_014_rad_is_now_placed() -> None:
    """Trial 72 of ``clutter`` level 12 (``best``): the transfer ended 0.014 rad short."""
    strict = _clutter_trial(72, "place=tests.plugins.scenarios:StrictTransfer")
    assert strict["failure_reason"] == FailureReason.EXECUTION_FAILED.value
    assert "error 0.014 rad" in str(strict["message"])
    now = _clutter_trial(72)
    assert now["object"] == "bleach_cleanser"
    assert now["outcome"] == SUCCESS, now["message"]
