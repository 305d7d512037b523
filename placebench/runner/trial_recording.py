"""A trial's recording: its states at 30 Hz, stage boundaries with their products, and its verdict.

:class:`TrialRecorder` wraps the judge's stage callbacks: each stage's start, and its end with the
key facts of its product (:func:`~placebench.pipeline.product_facts.product_facts`: the chosen
stable pose, the surface, the base goal, the site and roll), are events of the recording; the
release is one too. At the end the whole row (the verdict, the intended and final object poses)
goes into the recording's ``meta``, and the file is kept if the run's ``--record`` policy keeps
trials with that outcome (``RUN/recordings/gGGG-tTTTTTT.npz``). Recording every trial costs a
read-only controller; only the kept ones are written (``--record none`` samples nothing).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

from placebench.evaluation.trial_world import TrialWorld
from placebench.outcomes import Stage
from placebench.pipeline.pipeline import PipelineResult
from placebench.pipeline.product_facts import product_facts
from placebench.runner.trial_spec import RECORDINGS, ArtifactPolicy, TrialSpec
from placebench.sim.recording import DEFAULT_RATE, StateRecorder

logger = logging.getLogger(__name__)

#: Label of a stage's start and end events.
START, END = "start", "end"
#: Label of the release event.
RELEASE = "release"


def stage_label(stage: Stage | str, what: str) -> str:
    """An event's label: ``"<stage> start"`` or ``"<stage> end"``."""
    return f"{stage.value if isinstance(stage, Stage) else stage} {what}"


class TrialRecorder:
    """Records a trial's world and its stages.

    Args:
        spec: The trial (its ``record`` policy and ``run_dir``).
        world: The trial's world (the recorder joins its simulation's controllers).
        started: The callback to chain for each stage's start.
        succeeded: The callback to chain for each stage's product.
        rate: Samples per simulated second.
    """

    def __init__(
        self,
        spec: TrialSpec,
        world: TrialWorld,
        started: Callable[[Stage], None],
        succeeded: Callable[[Stage, Any], None],
        rate: float = DEFAULT_RATE,
    ) -> None:
        self._spec = spec
        self._world = world
        self._started = started
        self._succeeded = succeeded
        self._starts: dict[Stage, float] = {}
        #: The last judged stage's end, written when the next stage starts or the trial ends: a
        #: check after the judge (``StageRecord.judged``) may still fail that stage.
        self._pending: tuple[Stage, float, dict[str, Any]] | None = None
        self.recorder = StateRecorder(world.sim.model, rate)
        #: Whether states are sampled (``--record none``, or no run directory: not at all).
        self.active = spec.run_dir is not None and spec.record is not ArtifactPolicy.NONE
        if self.active:
            world.sim.add_controller(self.recorder)

    def started(self, stage: Stage) -> None:
        """A stage starts (the pipeline's ``on_start``)."""
        self._write_pending()
        self._starts[stage] = self._world.sim.time
        self.recorder.mark(self._world.sim.time, stage_label(stage, START))
        self._started(stage)

    def succeeded(self, stage: Stage, product: Any) -> None:
        """A stage ended with its product (the pipeline's observer).

        Its end event is written when the next stage starts, or at :meth:`finish` with the
        failure where the check after the judge failed the stage (``StageRecord.judged``).
        """
        if stage is not Stage.PLACE:  # the place stage's facts come with the result, below
            self._pending = (stage, self._world.sim.time, {"ok": True, **product_facts(stage, product)})
        self._succeeded(stage, product)

    def _write_pending(self, **override: Any) -> None:
        if self._pending is not None:
            stage, time, facts = self._pending
            self.recorder.mark(time, stage_label(stage, END), **{**facts, **override})
            self._pending = None

    def finish(self, result: PipelineResult, row: dict[str, Any]) -> dict[str, Any]:
        """Closes the recording after the judge; returns the row's recording columns.

        Args:
            result: What the pipeline produced.
            row: The trial's finished row (without its files' columns).
        """
        place = result.place
        # A stage whose product was judged and which the check after it then failed is the
        # last one run: its one end event holds the product's facts and the failure.
        judged = result.records[-1] if result.records and result.records[-1].judged else None
        for record in result.records:
            if record.stage is Stage.PLACE or not record.success:
                start = self._starts.get(record.stage, 0.0)
                facts: dict[str, Any] = {"ok": record.success}
                if record.failure is not None:
                    facts.update(failure=record.failure.value, message=record.message[:300])
                if record.stage is Stage.PLACE and place is not None:
                    facts.update(product_facts(Stage.PLACE, place))
                if record is judged and self._pending is not None:
                    self._write_pending(**facts)
                    continue
                self.recorder.mark(start + record.sim_time, stage_label(record.stage, END), **facts)
        self._write_pending()
        if place is not None and place.release_time is not None:
            self.recorder.mark(place.release_time, RELEASE)
        self._world.sim.remove_controller(self.recorder)
        path = self._spec.artifact(RECORDINGS, ".npz")
        if not self.active or path is None or not self._spec.record.keeps(row.get("outcome")):
            return {}
        recording = self.recorder.finish(self._world.sim.data, {"row": row})
        try:
            size = recording.save(path)
        except OSError as exc:  # the trial's result stands without its recording
            logger.warning("trial %d: recording not kept (%s)", self._spec.trial, exc)
            return {"recording_error": str(exc)[:200]}
        logger.info("recording: %s (%d frames, %d bytes)", path, recording.frames, size)
        return {"recording": f"{RECORDINGS}/{path.name}", "recording_bytes": size}
