"""Paired comparison of algorithms run on identical trials.

Two algorithms of one stage run on the same trials (same seeds, same scenes) give paired
outcomes; comparing their rates as if independent wastes that pairing. For each pair this reports
the agreement table (both succeed, only one, neither), the difference in success rate with a 95 %
interval for paired proportions (Wald, from the discordant pairs, clamped to [-1, 1]), and the
exact McNemar test on the discordant pairs (binomial, two-sided). Trials where either has no value
for the metric are left out of that pair.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import pandas as pd
from scipy import stats

from placebench.evaluation.statistics import Z95
from placebench.evaluation.trial_row import COLUMNS, StageMetric, UnknownColumnError, check_column
from placebench.exceptions import InvalidChoiceError
from placebench.report.regression import check_same_version


@dataclass(frozen=True)
class PairedComparison:
    """Paired outcomes of algorithm ``a`` and ``b`` on the same trials.

    Attributes:
        a: The first algorithm.
        b: The second.
        trials: Trials with a value for both.
        both: Both succeeded.
        only_a: Only ``a`` succeeded.
        only_b: Only ``b`` succeeded.
        neither: Neither succeeded.
        difference: rate(b) - rate(a).
        ci_low: Lower end of its 95 % interval.
        ci_high: Upper end.
        p_value: Exact McNemar p-value (1 when there are no discordant pairs).
    """

    a: str
    b: str
    trials: int
    both: int
    only_a: int
    only_b: int
    neither: int
    difference: float
    ci_low: float
    ci_high: float
    p_value: float

    @property
    def rate_a(self) -> float:
        """Success rate of ``a``."""
        return (self.both + self.only_a) / self.trials if self.trials else math.nan

    @property
    def rate_b(self) -> float:
        """Success rate of ``b``."""
        return (self.both + self.only_b) / self.trials if self.trials else math.nan


def paired(a: str, b: str, outcome_a: pd.Series, outcome_b: pd.Series) -> PairedComparison:
    """Compares two aligned boolean series (index = trial)."""
    joined = pd.concat([outcome_a.rename("a"), outcome_b.rename("b")], axis=1, join="inner").dropna()
    x, y = joined["a"].astype(bool), joined["b"].astype(bool)
    n = len(joined)
    both, only_a, only_b = int((x & y).sum()), int((x & ~y).sum()), int((~x & y).sum())
    neither = n - both - only_a - only_b
    if n == 0:
        return PairedComparison(a, b, 0, 0, 0, 0, 0, math.nan, math.nan, math.nan, math.nan)
    diff = (only_b - only_a) / n
    se = math.sqrt(max((only_a + only_b) - (only_b - only_a) ** 2 / n, 0.0)) / n
    low, high = max(-1.0, diff - Z95 * se), min(1.0, diff + Z95 * se)
    discordant = only_a + only_b
    p = float(stats.binomtest(only_b, discordant, 0.5).pvalue) if discordant else 1.0
    return PairedComparison(a, b, n, both, only_a, only_b, neither, diff, low, high, p)


def check_columns(metric: str, by: str | None, table: pd.DataFrame | None = None) -> None:
    """Checks ``--metric`` and ``--by`` name columns a comparison can use.

    Args:
        metric: A per-trial success column (a :class:`StageMetric` value).
        by: A column of the trials table to break down by, or None.
        table: The trials table, when it exists; otherwise the row schema is checked.

    Raises:
        InvalidChoiceError: Listing the valid metrics, or the columns of the table.
    """
    metrics = [m.value for m in StageMetric]
    if metric not in metrics:
        raise InvalidChoiceError("--metric", metric, metrics)
    if by is None:
        return
    if table is not None:
        if by not in table.columns:
            raise InvalidChoiceError("--by column", by, sorted(table.columns))
    else:
        try:
            check_column(by)
        except UnknownColumnError:
            raise InvalidChoiceError("--by column", by, sorted(COLUMNS)) from None


#: What ``compare --stack A,B`` compares: the trials' ``stack`` column.
STACK = "stack"


def compare_table(
    table: pd.DataFrame, stage: str, metric: str = StageMetric.PLACING.value, by: str | None = None
) -> list[tuple[Any, PairedComparison]]:
    """Every algorithm of ``stage`` against the first one, overall and per value of ``by``.

    Args:
        table: A trials table with several values in ``algo_<stage>`` (or in ``stack``).
        stage: The stage compared (``"stack"``: whole stacks, ``run --stack A,B``).
        metric: The per-trial success column.
        by: A column to break the comparison down by (e.g. ``clutter_level``).

    Returns:
        ``(group value or "all", comparison)`` pairs.
    """
    if "benchmark_version" in table:
        check_same_version({f"rows of version {v}": v for v in table["benchmark_version"].unique()})
    column = STACK if stage == STACK else f"algo_{stage}"
    names = list(dict.fromkeys(table[column]))
    out: list[tuple[Any, PairedComparison]] = []
    groups: list[tuple[Any, pd.DataFrame]] = [("all", table)]
    if by is not None:
        groups += list(table.groupby(by, sort=True))
    for value, frame in groups:
        series = {n: frame[frame[column] == n].set_index("trial")[metric] for n in names}
        for other in names[1:]:
            out.append((value, paired(names[0], other, series[names[0]], series[other])))
    return out


def format_comparisons(rows: list[tuple[Any, PairedComparison]], by: str | None, metric: str) -> str:
    """The comparison as a terminal table."""
    label = by or "trials"
    lines = [
        f"{label:>12s} {'a':>14s} {'b':>14s} {'n':>4s} {'both':>5s} {'a only':>6s} {'b only':>6s} "
        f"{'neither':>7s} {'rate a':>7s} {'rate b':>7s} {'b - a':>7s} {'95% CI':>17s} {'McNemar p':>9s}"
    ]
    for value, c in rows:
        if c.trials == 0:  # no trial of the pair has the metric (e.g. placing in a robot-free suite)
            lines.append(
                f"{value!s:>12s} {c.a[-14:]:>14s} {c.b[-14:]:>14s} {0:4d} {'-':>5s} {'-':>6s} {'-':>6s} "
                f"{'-':>7s} {'-':>7s} {'-':>7s} {'-':>7s} {'-':>17s} {'-':>9s}  no trial has {metric}"
            )
            continue
        lines.append(
            f"{value!s:>12s} {c.a[-14:]:>14s} {c.b[-14:]:>14s} {c.trials:4d} {c.both:5d} {c.only_a:6d} "
            f"{c.only_b:6d} {c.neither:7d} {c.rate_a:7.1%} {c.rate_b:7.1%} {c.difference:+7.1%} "
            f"[{c.ci_low:+6.1%}, {c.ci_high:+6.1%}] {c.p_value:9.3g}"
        )
    return f"paired comparison of {metric}\n" + "\n".join(lines)
