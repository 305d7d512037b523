"""``recover=pick-up`` in whole trials: a tipped object is taken from above and placed again."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from placebench.config import load_suite
from placebench.outcomes import Stage
from placebench.pipeline.stacks import load_stack
from placebench.placing.recover import Recoverer
from placebench.runner.trial import run_trial
from placebench.runner.trial_spec import FAILURE, SUCCESS, TrialResult, TrialSpec


def _trial(suite: str, index: int, *choices: str) -> TrialResult:
    algorithms = load_stack("best").algorithms(tuple(choices))
    return run_trial(TrialSpec(load_suite(suite), index, 0, algorithms, stack="best"))


@pytest.mark.slow  # two whole trials with a rescan each (about 40 s); the faster test below runs the stage
def test_a_banana_that_tipped_over_is_picked_up_from_above_and_placed_again() -> None:
    # `full` trial 185: `best` sets a banana down on a shelf, on a face its grasp spares, and it
    # tips over (`wrong_pose`, turned 114 deg). Seen lying so, it is picked up from above; the
    # base backs off the shelf before the scan (beside it, the shelf filled the scan's box).
    left = _trial("full", 185, "recover=none")
    result = _trial("full", 185)  # `best` picks it up
    row: dict[str, Any] = result.row
    assert row["object"] == "banana"
    assert (left.row["outcome"], left.row["failure_reason"]) == (FAILURE, "wrong_pose")
    assert left.row["picked_up"] is False
    assert left.row["sim_recover"] == 0.0
    assert row["placed_as_planned"] is False
    assert row["picked_up"] is True
    assert result.pipeline is not None
    stages = [r.stage for r in result.pipeline.records]
    assert stages[-6:] == [
        Stage.PLACE,
        Stage.RECOVER,
        Stage.MODEL_OBJECT,
        Stage.STABLE_POSE,
        Stage.APPROACH,
        Stage.PLACE,
    ]
    assert "backed off 0.7 m" in row["recovery"]
    # The model in the new grip is the banana's size, not the shelf's.
    assert result.pipeline.scan is not None
    assert float(np.max(np.ptp(result.pipeline.scan.model.points, axis=0))) < 0.3
    # The judge judged the second release; Modules 1 and 2 keep their first run's metrics.
    assert row["outcome"] == SUCCESS, row["message"]
    assert row["rotation_deg"] < 10.0
    assert row["stable_pose"] == left.row["stable_pose"]
    assert row["support_normal_z"] == left.row["support_normal_z"]
    assert row["sim_model_object"] > left.row["sim_model_object"] + 5.0
    # The first release is the same in both: everything before the look is shared.
    assert row["sim_find_surface"] == left.row["sim_find_surface"]


class Broken(Recoverer):
    """A recoverer with a bug."""

    name = "broken"

    def run(self, robot, context, surface, place, model, rng):  # type: ignore[no-untyped-def]
        raise RuntimeError("a bug in the recoverer")


def test_a_recoverer_that_raises_ends_the_trial_at_its_stage_and_nothing_is_judged() -> None:
    result = _trial("basic", 0, f"recover={__name__}:Broken")
    row = result.row
    assert (row["outcome"], row["failure_stage"], row["failure_reason"]) == ("error", "recover", "error")
    assert "a bug in the recoverer" in row["message"]
    assert row["recovery"].startswith("error: RuntimeError")
    assert result.pipeline is not None
    assert result.pipeline.place is None  # the release is not judged: the object may have moved
