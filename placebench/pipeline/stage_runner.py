"""Running one stage of the pipeline: timed, logged, observed, and a failure kept as data.

A stage ends with its product or with a named :class:`~placebench.outcomes.FailureReason`
(:class:`~placebench.outcomes.StageError`); any other exception inside it (a plug-in's bug, a
diverging simulation) is recorded as ``error`` with the stage it happened in, never raised.
"""

from __future__ import annotations

import logging
import time
import traceback
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from placebench.outcomes import FailureReason, Stage, StageError
from placebench.pipeline.pipeline_result import StageObserver, StageRecord, StartObserver, log_end

if TYPE_CHECKING:
    from placebench.robot.interface import RobotInterface

logger = logging.getLogger(__name__)


class StageRunner:
    """Runs a trial's stages one by one and keeps their records.

    Args:
        robot: The robot (its clock times each stage; it is told which stage runs).
        observer: Called after each successful stage with its product.
        on_start: Called as each stage starts.
        stop_before: A stage not to run (:meth:`run` returns None for it at once).
    """

    def __init__(
        self,
        robot: RobotInterface,
        observer: StageObserver | None = None,
        on_start: StartObserver | None = None,
        stop_before: Stage | None = None,
    ) -> None:
        self.robot = robot
        self.observer = observer
        self.on_start = on_start
        self.stop_before = stop_before
        self.records: list[StageRecord] = []

    def run(
        self, which: Stage, name: str, body: Callable[[], Any], after: Callable[[], None] | None = None
    ) -> Any:
        """Runs ``body`` as stage ``which`` (plug-in ``name``, "" for a fixed stage).

        Args:
            which: The stage.
            name: Its plug-in's name ("" for a fixed stage).
            body: The stage itself; returns its product or raises.
            after: A check run once the product has been judged (the grip at the end of a
                search or a drive). A :class:`StageError` from it fails the
                stage; its record then says ``judged``, and the product keeps its verdict.

        Returns:
            Its product, or None where it failed or is ``stop_before`` (each caller then ends
            the pipeline with the records so far).
        """
        if which is self.stop_before:
            return None
        if self.on_start is not None:
            self.on_start(which)
        robot = self.robot
        robot.begin_stage(which.value)
        wall0, sim0 = time.perf_counter(), robot.time
        logger.info("%s started (%s) at sim %.2f s", which.value, name or "fixed stage", sim0)
        failure: FailureReason | None = None
        message = ""
        value = None
        try:
            value = body()
        except StageError as exc:
            failure, message = exc.reason, exc.message
        except Exception as exc:  # a plug-in's bug is recorded, not raised
            failure = FailureReason.ERROR
            message = (
                f"{type(exc).__name__}: {exc} | "
                + "".join(traceback.format_exception(exc, limit=-3)).replace("\n", " ")[-600:]
            )
            logger.error("%s raised", which.value, exc_info=True)
        wall, sim = time.perf_counter() - wall0, robot.time - sim0  # the judge's time is not the stage's
        judged = False
        if failure is None and self.observer is not None:
            self.observer(which, value)
            judged = True
        if failure is None and after is not None:
            try:
                after()
            except StageError as exc:
                failure, message = exc.reason, exc.message
        record = StageRecord(
            which,
            name,
            wall,
            sim,
            failure is None,
            failure,
            message,
            judged=judged and failure is not None,
        )
        self.records.append(record)
        log_end(record, value)
        return value if failure is None else None
