"""Why trials failed: counts per (stage, reason), with example trials, for the terminal and reports."""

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
