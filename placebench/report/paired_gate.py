"""The regression gate of ``report`` and ``nightly``: paired where the two runs hold the same trials.

Two runs of one suite, benchmark version, master seed and settings hold the same trials (each
trial's seed derives from those alone, so the same scene, object and grasp): their outcomes are
compared trial by trial, as ``placebench diff`` does. A metric regresses when the current run is
worse with an exact McNemar p below :data:`~placebench.report.run_diff.ALPHA`; the interval is
the paired one. Pairing tells far smaller changes apart than comparing the two rates as
independent samples (Newcombe's interval, :func:`~placebench.report.regression.changes`), which
stays the test for runs that do not hold the same trials (another seed, other settings, other
trial counts whose shared trials are compared only where they are shared).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Protocol

import pandas as pd

from placebench.evaluation.acceptance import METRICS, algorithm_columns
from placebench.replay.run_directory import RunDirectory, RunDirectoryError
from placebench.report.compare import paired
from placebench.report.regression import Change, changes, check_comparable
from placebench.report.run_diff import ALPHA, NotPairedError, check_paired, first_other_seed

logger = logging.getLogger(__name__)


class Run(Protocol):
    """A result directory as the report reads it (``html_report.RunData``)."""

    @property
    def path(self) -> Path:
        """The directory."""

    @property
    def summary(self) -> dict[str, Any]:
        """Its ``summary.json``."""

    @property
    def table(self) -> pd.DataFrame:
        """Its ``trials.parquet``."""


def _keyed(table: pd.DataFrame) -> pd.Series:
    """Each row's algorithm group as ``stage=name, ...`` text (the summary's group key)."""
    cols = sorted(algorithm_columns(table))
    return (
        table[cols]
        .astype(str)
        .apply(lambda row: ", ".join(f"{c.removeprefix('algo_')}={row[c]}" for c in cols), axis=1)
    )


def pairable(baseline: Path, current: Path) -> bool:
    """Whether the two result directories hold the same trials (see the module docstring)."""
    try:
        check_paired(RunDirectory(baseline), RunDirectory(current))
    except (NotPairedError, RunDirectoryError) as exc:
        logger.info("not paired, the rates are compared as independent samples: %s", exc)
        return False
    return True


def paired_changes(baseline: pd.DataFrame, current: pd.DataFrame, suite: str) -> list[Change] | None:
    """Every metric of every group both trials tables hold, compared trial by trial.

    Args:
        baseline: The baseline run's trials table.
        current: The current run's trials table.
        suite: The suite's name.

    Returns:
        The changes; None where a shared trial's seed differs (then the runs are not paired).
    """
    if baseline.empty or current.empty or not algorithm_columns(baseline) or not algorithm_columns(current):
        return []
    base, cur = baseline.assign(_key=_keyed(baseline)), current.assign(_key=_keyed(current))
    out: list[Change] = []
    for key, frame in cur.groupby("_key", sort=False):
        earlier = base[base["_key"] == key]
        if earlier.empty:
            continue
        a, b = earlier.set_index("trial"), frame.set_index("trial")
        shared = a.index.intersection(b.index)
        if first_other_seed(a, b, shared) is not None:
            return None
        for m in METRICS:
            if m.column not in a or m.column not in b:
                continue
            if m.object_class and "object_class" not in b:
                continue  # no trial got as far as its scene
            rows = shared
            if m.object_class:
                rows = shared[(b.loc[shared, "object_class"] == m.object_class).to_numpy()]
            c = paired("baseline", "current", a.loc[rows, m.column], b.loc[rows, m.column])
            if c.trials == 0:
                continue
            worse = c.difference < 0 and c.p_value < ALPHA
            rates = (c.rate_a, c.rate_b, c.ci_low, c.ci_high)
            out.append(Change(suite, str(key), m.name, *rates, worse, c.trials, c.p_value))
    return out


def run_changes(baseline: Run, current: Run) -> list[Change]:
    """The current run's changes against the baseline: paired where they hold the same trials.

    Raises:
        VersionMismatchError: If the runs are of different benchmark versions or depth backends.
    """
    check_comparable(baseline.summary, current.summary)
    if pairable(baseline.path, current.path):
        found = paired_changes(baseline.table, current.table, str(current.summary["suite"]))
        if found is not None:
            return found
    return changes(baseline.summary, current.summary)
