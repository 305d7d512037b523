"""The trials table's schema, and :class:`TrialRow`, the only writer of its rows.

Every column a trial's row may hold is declared here, once: the fixed columns in
:data:`COLUMNS`, the families of per-stage and per-axis columns in :data:`FAMILIES`. The runner
writes rows only through :class:`TrialRow` (an unknown column is an error, not a silent new
column), and the summary, the report and ``compare`` read them by these names
(:class:`StageMetric`, :class:`~placebench.outcomes.Outcome`, :data:`STAGE_TIME_COLUMNS`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from enum import Enum
from types import MappingProxyType
from typing import Any

from placebench.outcomes import Stage


class StageMetric(Enum):
    """The per-trial success columns of the stages (True, False or missing where not run)."""

    SURFACE_DETECTION = "surface_detection"
    OBJECT_MODEL = "object_model"
    STABLE_POSE = "stable_pose"
    BASE_APPROACH = "base_approach"
    PLACING = "placing"


#: The per-trial metric of each stage that has one (its denominator: every trial where it started).
STAGE_METRIC: Mapping[Stage, StageMetric] = MappingProxyType(
    {
        Stage.MODEL_OBJECT: StageMetric.OBJECT_MODEL,
        Stage.STABLE_POSE: StageMetric.STABLE_POSE,
        Stage.FIND_SURFACE: StageMetric.SURFACE_DETECTION,
        Stage.APPROACH: StageMetric.BASE_APPROACH,
    }
)

#: The fixed columns of a trial's row and what each holds.
COLUMNS: Mapping[str, str] = MappingProxyType(
    {
        # Identity.
        "suite": "the suite's name",
        "group": "index of the algorithm combination in the run",
        "trial": "trial index",
        "master_seed": "the run's master seed",
        "seed": "the trial's seed, from (master seed, suite, trial)",
        "benchmark_version": "version of the success definitions",
        "placebench_version": "package version",
        "mujoco_version": "MuJoCo version",
        "python_version": "Python version",
        "git_revision": "commit of the checkout",
        "stack": "the named stack of the trial's algorithms (run --stack), absent without one",
        # The scene (truth, recorded for analysis; never seen by a stage).
        "object": "held object's name",
        "object_class": "simple or complex",
        "side": "the gripper holding the object at the start",
        "clutter_level": "clutter objects asked for, per surface",
        "clutter_placed": "clutter objects placed, all surfaces (fewer than asked where a top was full)",
        "clutter_coverage": "share of the table top the clutter covers",
        "surfaces": "true placement surfaces in the scene",
        "depth_backend": "how the head Kinect's depth was computed: render or raycast",
        # The outcome.
        "outcome": "success, failure or error (Outcome)",
        "failure_stage": "the stage that failed (Stage value, '' on success)",
        "failure_reason": "why (FailureReason value, '' on success)",
        "message": "what happened",
        **{
            m.value: f"{m.value} success of the trial (missing where the stage did not run)"
            for m in StageMetric
        },
        # Measurements.
        "model_points": "points of the object model",
        "scan_views_skipped": "scan views left out: their move would swing the object into the arm",
        "stable_pose_drift_deg": "largest rotation of the robot-free check's draws, degrees",
        "stable_pose_v1": "benchmark version 1's robot-free verdict (undisturbed set-down), for comparison",
        "surface_height_error": (
            "the found surface's height minus the true top's under its centroid, metres (missing "
            "where no true top lies under it)"
        ),
        "rotation_deg": "rotation between intended and final pose, degrees",
        "clutter_moved": "largest clutter displacement, metres",
        "collisions": "robot-scene contacts during motion, comma-separated",
        "object_struck": (
            "scene bodies the object touched while a gripper held it, but the true surface matched "
            "to the chosen one (world: the floor), comma-separated; not part of the verdict"
        ),
        "resting_on": "what the object rests on, comma-separated",
        "descent_blocked": "whether the descent stopped early on contact",
        "handed_over": "whether the regrasp stage handed the object to the other gripper",
        "picked_up": "whether the recover stage took the object again after the release",
        "placed_as_planned": "whether the recover stage saw the object stand as planned (absent: not looked)",
        "recovery": "what the recover stage did, in words",
        "pose_rank": "rank of the stable pose used (0 the best)",
        "crowded_site": "whether the site was one of the least crowded, offered where no pose had room",
        "candidates": "placement candidates tried",
        "sim_total": "simulated seconds of the trial",
        "time_total": "wall seconds of the trial",
        "time_scene": "wall seconds of scene generation",
        "memory_peak_mb": "peak resident memory of the trial's process, MiB (Linux ru_maxrss)",
        "cpu_total": (
            "CPU seconds (user and system) of the trial's process: its cost, steadier than its wall "
            "time on a loaded or shared machine"
        ),
        "image_start": "start PNG",
        "image_end": "end PNG",
        "image_error": "why there are no images",
        "recording": "the trial's recording, relative to the run directory (placebench view/video)",
        "recording_bytes": "size of the recording file, bytes",
        "recording_error": "why the recording was not kept",
        "log": "the trial's log file, relative to the run directory (placebench show)",
    }
)

#: Families of columns: a pattern and what a member holds.
FAMILIES: Mapping[str, str] = MappingProxyType(
    {
        r"algo_[a-z_]+": "the plug-in chosen for a stage",
        r"time_(" + "|".join(s.value for s in Stage) + ")": "wall seconds of a stage",
        r"sim_(" + "|".join(s.value for s in Stage) + ")": "simulated seconds of a stage",
        r"support_normal_[xyz]": "predicted support normal in the object's mesh frame",
        r"(intended|final)_pos_[xyz]": "object position at release (intended) and at rest (final), metres",
        r"(intended|final)_quat_[wxyz]": "object orientation, unit quaternion",
    }
)
_FAMILY = re.compile("|".join(f"(?:{p})" for p in FAMILIES))

#: The stage-time columns in pipeline order (the scene first, the whole trial last).
STAGE_TIME_COLUMNS: tuple[str, ...] = (
    "scene",
    *(s.value for s in Stage if s not in (Stage.JUDGE, Stage.TRIAL)),
    "total",
)


def machine_measurements(columns: Iterable[str]) -> list[str]:
    """The columns that measure the machine, not the trial (wall and CPU times, memory).

    They differ between two runs of the same trial; every other column is reproducible.
    """
    return [c for c in columns if c.startswith("time_") or c in ("memory_peak_mb", "cpu_total")]


#: Columns naming a trial's files (images, recording, log): what was kept, not what happened.
ARTIFACT_COLUMNS = (
    "image_start",
    "image_end",
    "image_error",
    "recording",
    "recording_bytes",
    "recording_error",
    "log",
)


def outcome_columns(columns: Iterable[str]) -> list[str]:
    """The columns two runs of the same trial must agree on (no machine measurement, no file)."""
    skip = set(machine_measurements(columns)) | set(ARTIFACT_COLUMNS)
    return [c for c in columns if c not in skip]


class UnknownColumnError(KeyError):
    """A row was given a column the schema does not declare."""


def check_column(name: str) -> str:
    """``name`` if the schema declares it.

    Raises:
        UnknownColumnError: Otherwise.
    """
    if name in COLUMNS or _FAMILY.fullmatch(name):
        return name
    raise UnknownColumnError(f"trial rows have no column {name!r}; see placebench.evaluation.trial_row")


class RowBuilder:
    """A row being written: a dict that refuses columns the schema does not declare.

    Args:
        values: Initial columns.
    """

    def __init__(self, values: Mapping[str, Any] | None = None) -> None:
        self._values: dict[str, Any] = {}
        self.update(values or {})

    def __setitem__(self, name: str, value: Any) -> None:
        self._values[check_column(name)] = value

    def __getitem__(self, name: str) -> Any:
        return self._values[name]

    def __contains__(self, name: object) -> bool:
        return name in self._values

    def get(self, name: str, default: Any = None) -> Any:
        """The column's value, or ``default``."""
        return self._values.get(name, default)

    def update(self, values: Mapping[str, Any]) -> None:
        """Sets several columns."""
        for name, value in values.items():
            self[name] = value

    def freeze(self) -> TrialRow:
        """The finished row."""
        return TrialRow(MappingProxyType(dict(self._values)))


@dataclass(frozen=True)
class TrialRow(Mapping[str, Any]):
    """A finished trial's row: a read-only mapping of declared columns to values.

    Attributes:
        columns: The columns and their values.
    """

    columns: Mapping[str, Any]

    def __post_init__(self) -> None:
        for name in self.columns:
            check_column(name)

    def __getitem__(self, name: str) -> Any:
        return self.columns[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns)

    def __len__(self) -> int:
        return len(self.columns)

    def as_dict(self) -> dict[str, Any]:
        """A plain dict of the columns (for JSON and pandas)."""
        return dict(self.columns)
