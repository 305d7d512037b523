"""``placebench rerun``: one trial of a run again, in this process, checked against its row.

The trial runs in the calling process (not in a forked child), so ``breakpoint()``, ``pdb`` and
print debugging work inside a plug-in; its row must equal the stored one in every column that
describes the trial (not the wall times, memory, the files it kept, or the versions that made it:
:func:`~placebench.evaluation.trial_row.outcome_columns`).

With plug-in choices (``--algo stage=name``) it is a what-if instead: the same scene, seeds and
suite with another plug-in at some points, and the columns that then differ from the stored row.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass, replace
from typing import Any

from placebench.evaluation.trial_row import outcome_columns
from placebench.replay.run_directory import RunDirectory, TrialId
from placebench.runner.results import stored_form
from placebench.runner.trial import run_trial
from placebench.versions import versions


@dataclass(frozen=True)
class Difference:
    """A column the re-run disagrees on.

    Attributes:
        column: The column.
        stored: Its value in the stored row (None: missing).
        now: Its value now (None: missing).
    """

    column: str
    stored: Any
    now: Any


@dataclass(frozen=True)
class RerunResult:
    """A re-run trial.

    Attributes:
        row: The row the trial produced now (as it would be stored).
        stored: The row stored by the run.
        differences: The trial's columns that differ.
        version_notes: Versions that differ from those that made the stored row.
    """

    row: dict[str, Any]
    stored: dict[str, Any]
    differences: tuple[Difference, ...]
    version_notes: tuple[str, ...]

    @property
    def reproduced(self) -> bool:
        """Whether every column of the trial matched."""
        return not self.differences


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    return bool(a == b)


def compare_rows(
    stored: dict[str, Any], now: dict[str, Any], known: Collection[str] | None = None
) -> tuple[Difference, ...]:
    """The columns of the trial (not the machine, files or versions) on which two rows differ.

    Args:
        stored: The stored row.
        now: The row made now.
        known: The columns the version that stored the row wrote (None: every column). A column
            outside them is newer than the row and is not compared.
    """
    stamp = set(versions())
    columns = [
        c
        for c in outcome_columns(sorted(set(stored) | set(now)))
        if c not in stamp and (known is None or c in known)
    ]
    return tuple(
        Difference(c, stored.get(c), now.get(c)) for c in columns if not _same(stored.get(c), now.get(c))
    )


def rerun(run: RunDirectory, tid: TrialId, choices: Sequence[str] = ()) -> RerunResult:
    """Runs a finished trial again here and compares it with its stored row.

    Args:
        run: The run.
        tid: The trial.
        choices: ``stage=name`` plug-in choices applied over the trial's own (none: a
            reproduction).

    Raises:
        RunDirectoryError: If the trial has no row.
        AlgorithmSpecError, InvalidChoiceError, PluginError: If a choice is malformed or names
            no plug-in (before anything runs).
    """
    stored = run.row(tid)
    spec = run.spec(tid)
    if choices:
        spec = replace(spec, algorithms=spec.algorithms.with_choices(choices))
    now = stored_form(run_trial(spec).row)
    here = versions()
    notes = tuple(
        f"{k}: the row was made with {stored.get(k)!r}, this is {v!r}"
        for k, v in here.items()
        if k in stored and stored.get(k) != v
    )
    newer = sorted(c for c in outcome_columns(sorted(now)) if c not in run.columns and c not in here)
    if newer:
        notes += (f"columns newer than the run, not compared: {', '.join(newer)}",)
    return RerunResult(now, stored, compare_rows(stored, now, run.columns), notes)
