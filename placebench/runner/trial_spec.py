"""What a worker is handed for one trial (:class:`TrialSpec`) and what it returns (:class:`TrialResult`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

from placebench.choices import parse_choice
from placebench.config import SuiteConfig
from placebench.constants import BENCHMARK_VERSION
from placebench.evaluation.placing_judge import PlacingVerdict
from placebench.evaluation.trial_row import STAGE_METRIC, RowBuilder
from placebench.outcomes import FailureReason, Outcome, Stage
from placebench.pipeline.algorithms import Algorithms
from placebench.pipeline.pipeline import PipelineResult
from placebench.scene.trial_scene import TrialScene
from placebench.seeding import trial_seed

#: Outcome values of a trial row.
SUCCESS, FAILURE, ERROR = Outcome.SUCCESS.value, Outcome.FAILURE.value, Outcome.ERROR.value


class ArtifactPolicy(Enum):
    """Which trials keep an artifact: start/end PNGs (``--images``), recordings (``--record``)."""

    NONE = "none"
    FAILURES = "failures"
    ALL = "all"

    @staticmethod
    def parse(value: str | ArtifactPolicy, what: str = "--images") -> ArtifactPolicy:
        """Parses a user-given name (listing the valid ones if unknown)."""
        return parse_choice(ArtifactPolicy, value, f"{what} value")

    def keeps(self, outcome: object) -> bool:
        """Whether a trial that ended in ``outcome`` (a row's ``outcome`` value) keeps it."""
        return self is ArtifactPolicy.ALL or (self is ArtifactPolicy.FAILURES and outcome != SUCCESS)


#: Sub-directories of a run directory holding per-trial files.
IMAGES, RECORDINGS, LOGS = "images", "recordings", "logs"


@dataclass(frozen=True)
class TrialSpec:
    """What a worker needs to run one trial (picklable).

    Attributes:
        suite: The resolved suite.
        trial: Trial index.
        master_seed: The run's master seed.
        algorithms: The plug-ins.
        objects_dir: A user mesh directory replacing the suite's held objects.
        group: Index of the algorithm combination in the run.
        images: Which trials get start/end PNGs.
        image_dir: Where they go.
        record: Which trials keep their recording (``run_dir/recordings/``).
        run_dir: The run's directory; each trial writes its log to ``run_dir/logs/`` (None:
            no log file, no recording).
        stack: The named stack of the trial's algorithms ("" for none).
    """

    suite: SuiteConfig
    trial: int
    master_seed: int
    algorithms: Algorithms = field(default_factory=Algorithms)
    objects_dir: str | None = None
    group: int = 0
    images: ArtifactPolicy = ArtifactPolicy.NONE
    image_dir: str | None = None
    record: ArtifactPolicy = ArtifactPolicy.NONE
    run_dir: str | None = None
    stack: str = ""

    @property
    def stem(self) -> str:
        """The trial's file stem in a run directory (``gGGG-tTTTTTT``)."""
        return trial_stem(self.group, self.trial)

    def artifact(self, kind: str, suffix: str) -> Path | None:
        """Where this trial's file of ``kind`` (:data:`RECORDINGS`, :data:`LOGS`) goes (None: no run)."""
        return None if self.run_dir is None else Path(self.run_dir) / kind / f"{self.stem}{suffix}"


def trial_stem(group: int, trial: int) -> str:
    """A trial's file stem in a run directory: rows, images, recordings and logs share it."""
    return f"g{group:03d}-t{trial:06d}"


@dataclass(frozen=True)
class TrialResult:
    """A judged trial.

    Attributes:
        row: The tidy row (see :func:`run_trial`).
        scene: The scene (None if it could not be generated).
        pipeline: What the pipeline produced (None if it did not run).
        verdict: The placing verdict (None if nothing was released).
    """

    row: dict[str, Any]
    scene: TrialScene | None = None
    pipeline: PipelineResult | None = None
    verdict: PlacingVerdict | None = None


def base_row(spec: TrialSpec) -> RowBuilder:
    """The identifying columns every row starts with."""
    row = RowBuilder(
        {
            "suite": spec.suite.name,
            "group": spec.group,
            "trial": spec.trial,
            "master_seed": spec.master_seed,
            "seed": trial_seed(spec.master_seed, spec.suite.name, spec.trial),
            "benchmark_version": BENCHMARK_VERSION,
        }
    )
    row.update({f"algo_{k}": v for k, v in spec.algorithms.recorded().items()})
    if spec.stack:
        row["stack"] = spec.stack
    return row


#: Failures that are a crash, hang or overrun of a stage or the trial, not a named outcome.
BROKEN = (FailureReason.ERROR, FailureReason.TIMEOUT, FailureReason.WALL_TIMEOUT)


def error_row(
    spec: TrialSpec,
    stage: Stage,
    reason: FailureReason,
    message: str,
    partial: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The row of a trial that could not run to its verdict (crash, timeout, no scene).

    A crash or a timeout counts as a placing failure and as a failure of the metric of the stage
    that was running (benchmark version 2: it never leaves that metric's denominator); a scene
    that could not be generated is no trial of the pipeline at all (no ``placing`` value).

    Args:
        spec: The trial.
        stage: The stage that was running (``trial`` when unknown).
        reason: Why the trial ended.
        message: What happened.
        partial: The row as it stood when the stage started (what was judged before survives).
    """
    row = base_row(spec)
    row.update(dict(partial or {}))
    row.update(
        {
            "outcome": ERROR if reason in BROKEN else FAILURE,
            "failure_stage": stage.value,
            "failure_reason": reason.value,
            "message": message[:1000],
        }
    )
    metric = STAGE_METRIC.get(stage)
    if metric is not None:
        row[metric.value] = False
    if reason is not FailureReason.SCENE_GENERATION_FAILED:
        row["placing"] = False
    return row.freeze().as_dict()
