"""The pipeline's stages and the named reasons a trial can fail for.

Every failed trial carries a :class:`Stage` and a :class:`FailureReason`; the runner stores both
as strings (the enum values), so they are stable column values across versions.
"""

from __future__ import annotations

from collections.abc import Mapping
from enum import Enum
from typing import Any

from placebench.exceptions import PlacebenchError


class Stage(Enum):
    """The pipeline's stages (the thesis's modules), in order, and the judge."""

    PREPARE = "prepare"
    MODEL_OBJECT = "model_object"
    STABLE_POSE = "stable_pose"
    #: Between Modules 2 and 3: keep the grip or change it (``regrasp``; not in the thesis).
    REGRASP = "regrasp"
    FIND_SURFACE = "find_surface"
    APPROACH = "approach"
    PLACE = "place"
    #: After the release: leave the object, or take it again where it tipped (``recover``;
    #: not in the thesis).
    RECOVER = "recover"
    JUDGE = "judge"
    #: The trial's process as a whole: a crash, a hang or exhausted memory, stage unknown.
    TRIAL = "trial"


class FailureReason(Enum):
    """Why a trial failed.

    Pipeline-side reasons end the pipeline at their stage; judge-side reasons are the verdict on
    a released object; ``error``, ``timeout``, ``invalid_output`` and ``wall_timeout`` are a
    stage's crash, overrun or bad product, recorded, never raised, and each counts as a failure
    of that stage's metric.
    """

    SCENE_GENERATION_FAILED = "scene_generation_failed"
    NOT_HOLDING = "not_holding"
    MODEL_FAILED = "model_failed"
    DROPPED_IN_TRANSIT = "dropped_in_transit"
    NO_STABLE_POSE = "no_stable_pose"
    SURFACE_NOT_FOUND = "surface_not_found"
    APPROACH_FAILED = "approach_failed"
    NO_SITE = "no_site"
    NO_ROOM = "no_room"
    IK_FAILED = "ik_failed"
    PLAN_FAILED = "plan_failed"
    EXECUTION_FAILED = "execution_failed"
    COLLISION = "collision"
    NOT_RELEASED = "not_released"
    UNSTABLE_AFTER_RELEASE = "unstable_after_release"
    FELL_OFF = "fell_off"
    WRONG_SURFACE = "wrong_surface"
    ON_CLUTTER = "on_clutter"
    WRONG_POSE = "wrong_pose"
    CLUTTER_DISTURBED = "clutter_disturbed"
    ERROR = "error"
    TIMEOUT = "timeout"
    #: A plug-in returned something that is not a valid product of its stage (NaN, wrong type,
    #: a non-unit normal, a degenerate polygon): a failure of that stage, never judged.
    INVALID_OUTPUT = "invalid_output"
    #: A wall-clock safety net fired (planner budgets are in collision checks; this means the
    #: machine was far slower than any budget assumes): reported, never silently ``plan_failed``.
    WALL_TIMEOUT = "wall_timeout"


class StageError(PlacebenchError):
    """A stage ended the trial with a named failure (caught by the pipeline, never escapes it).

    Args:
        reason: The named reason.
        message: What happened, for the trial's record.
    """

    def __init__(self, reason: FailureReason, message: str) -> None:
        super().__init__(message)
        self.reason = reason
        self.message = message


class Outcome(Enum):
    """A trial's outcome, the ``outcome`` column of its row.

    ``success``: the judge says placed; ``failure``: a named failure of a stage or the judge;
    ``error``: a stage or the trial's process crashed, hung or raised.
    """

    SUCCESS = "success"
    FAILURE = "failure"
    ERROR = "error"


def ending_text(row: Mapping[str, Any]) -> str:
    """How a trial ended, in a few words: ``success``, or ``OUTCOME at STAGE: REASON``.

    For example ``failure at place: wrong_pose``. A value the row lacks (missing, empty or NaN)
    reads ``?``. The CLI, the viewer's captions, ``show`` and ``diff`` all print this.

    Args:
        row: A trial's row (a dict or a pandas Series).
    """

    def text(key: str) -> str:
        value = row.get(key)
        return value if isinstance(value, str) and value else "?"

    outcome = text("outcome")
    if outcome == Outcome.SUCCESS.value:
        return outcome
    return f"{outcome} at {text('failure_stage')}: {text('failure_reason')}"
