"""Why trials failed: counts per (stage, reason), with example trials, for the terminal and reports.

Beside them, the trials whose held object struck the scene while held (the ``object_struck``
column: a measurement, not a failure), which no failure class shows.
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from placebench.outcomes import Outcome

#: Example trials listed per (stage, reason).
EXAMPLES = 5


@dataclass(frozen=True)
class FailureClass:
    """Trials that failed at one stage for one reason.

    Attributes:
        group: The algorithm group.
        stage: The stage that failed.
        reason: Why (a :class:`~placebench.outcomes.FailureReason` value).
        count: How many trials.
        trials: Their indices, in order.
    """

    group: int
    stage: str
    reason: str
    count: int
    trials: tuple[int, ...]


def failure_classes(table: pd.DataFrame) -> list[FailureClass]:
    """Every (group, stage, reason) with failed trials, most frequent first within each group."""
    if table.empty or "outcome" not in table:
        return []
    failed = table[table["outcome"] != Outcome.SUCCESS.value]
    classes = []
    for (group, stage, reason), part in failed.groupby(
        ["group", "failure_stage", "failure_reason"], sort=False
    ):
        trials = tuple(sorted(int(t) for t in part["trial"]))
        classes.append(FailureClass(int(group), str(stage), str(reason), len(trials), trials))
    return sorted(classes, key=lambda c: (c.group, -c.count, c.stage, c.reason))


def format_breakdown(table: pd.DataFrame, examples: int = EXAMPLES) -> str:
    """The terminal's failure breakdown (an empty string when every trial succeeded)."""
    classes = failure_classes(table)
    if not classes:
        return ""
    groups = sorted({c.group for c in classes})
    lines = ["failures (stage / reason: trials, examples; 'placebench show RUN --trial N' for one):"]
    for group in groups:
        if len(groups) > 1 or group:
            lines.append(f" group {group}:")
        for c in (c for c in classes if c.group == group):
            shown = ", ".join(str(t) for t in c.trials[:examples]) + (", ..." if c.count > examples else "")
            lines.append(f"  {c.stage + ' / ' + c.reason:40s} {c.count:5d}   trials {shown}")
    return "\n".join(lines)


def format_strikes(table: pd.DataFrame, examples: int = EXAMPLES) -> str:
    """The terminal's line on what held objects struck (an empty string where none struck anything).

    One line per algorithm group with a strike: how many of its trials, how many of those were
    placed, and the first ``examples`` of them with what their object struck.
    """
    if table.empty or "object_struck" not in table:
        return ""
    hit = table["object_struck"].fillna("").astype(str) != ""
    lines = []
    several = table["group"].nunique() > 1
    for group, part in table[hit].sort_values(["group", "trial"]).groupby("group", sort=True):
        placed = int((part["outcome"] == Outcome.SUCCESS.value).sum())
        pairs = list(zip(part["trial"], part["object_struck"], strict=True))
        shown = ", ".join(f"{int(t)} ({what})" for t, what in pairs[:examples])
        label = f"group {int(group)}, " if several or int(group) else ""
        lines.append(
            f"held object struck the scene while held ({label}object_struck, not judged): "
            f"{len(part)} of {int((table['group'] == group).sum())} trials, {placed} of them placed; "
            f"trials {shown}{', ...' if len(part) > examples else ''}"
        )
    return "\n".join(lines)
