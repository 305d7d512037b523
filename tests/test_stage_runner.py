"""The stage runner: a stage's product is judged, then a check after it may still fail the stage."""

from __future__ import annotations

from typing import Any

import pytest

from placebench.outcomes import FailureReason, Stage, StageError
from placebench.pipeline.stage_runner import StageRunner


class _Clock:
    """The two things the runner asks of a robot: which stage runs, and the simulated time."""

    def __init__(self) -> None:
        self.time = 0.0
        self.stages: list[str] = []

    def begin_stage(self, name: str) -> None:
        self.stages.append(name)


def _runner() -> tuple[StageRunner, list[tuple[Stage, Any]]]:
    seen: list[tuple[Stage, Any]] = []
    runner = StageRunner(_Clock(), lambda stage, product: seen.append((stage, product)))  # type: ignore[arg-type]
    return runner, seen


def _empty_hand() -> None:
    raise StageError(FailureReason.DROPPED_IN_TRANSIT, "the hand is empty")


def test_a_check_after_the_product_fails_the_stage_and_keeps_it_judged() -> None:
    runner, seen = _runner()
    assert runner.run(Stage.FIND_SURFACE, "ransac", lambda: "table", _empty_hand) is None
    assert seen == [(Stage.FIND_SURFACE, "table")]  # the product was judged first
    (record,) = runner.records
    assert (record.success, record.failure, record.judged) == (False, FailureReason.DROPPED_IN_TRANSIT, True)
    assert record.message == "the hand is empty"


def test_a_check_that_passes_leaves_the_stage_a_success() -> None:
    runner, seen = _runner()
    assert runner.run(Stage.APPROACH, "closest-point", lambda: "there", lambda: None) == "there"
    (record,) = runner.records
    assert (record.success, record.judged) == (True, False)
    assert seen == [(Stage.APPROACH, "there")]


@pytest.mark.parametrize("error", [StageError(FailureReason.NO_ROOM, "full"), RuntimeError("a bug")])
def test_a_stage_that_fails_is_neither_judged_nor_checked(error: Exception) -> None:
    runner, seen = _runner()
    checked: list[bool] = []

    def body() -> None:
        raise error

    assert runner.run(Stage.FIND_SURFACE, "ransac", body, lambda: checked.append(True)) is None
    (record,) = runner.records
    assert (record.success, record.judged, seen, checked) == (False, False, [], [])
    expected = FailureReason.NO_ROOM if isinstance(error, StageError) else FailureReason.ERROR
    assert record.failure is expected
