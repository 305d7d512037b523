"""Paired comparison of algorithms on identical trials."""

from __future__ import annotations

import pandas as pd
import pytest

from placebench.report.compare import compare_table, paired


def test_paired_counts_difference_and_mcnemar() -> None:
    # 20 trials: both succeed on 10, only b on 6, only a on 1, neither on 3.
    a = [True] * 10 + [False] * 6 + [True] + [False] * 3
    b = [True] * 10 + [True] * 6 + [False] + [False] * 3
    c = paired("any-reachable", "clearance", pd.Series(a), pd.Series(b))
    assert (c.trials, c.both, c.only_a, c.only_b, c.neither) == (20, 10, 1, 6, 3)
    assert c.rate_a == pytest.approx(11 / 20)
    assert c.rate_b == pytest.approx(16 / 20)
    assert c.difference == pytest.approx(0.25)
    assert c.ci_low < 0.25 < c.ci_high
    assert c.p_value == pytest.approx(0.125, abs=1e-3)  # exact binomial: 2 * P(X <= 1 | n=7, p=1/2)


def test_identical_outcomes_do_not_differ() -> None:
    s = pd.Series([True, False, True, True])
    c = paired("x", "y", s, s)
    assert c.difference == 0.0
    assert c.p_value == 1.0
    assert (c.ci_low, c.ci_high) == (0.0, 0.0)


def test_compare_table_pairs_by_trial_and_breaks_down() -> None:
    rows = []
    for trial in range(10):
        level = trial % 2
        rows.append(
            {"trial": trial, "algo_site": "any-reachable", "placing": level == 0, "clutter_level": level}
        )
        rows.append({"trial": trial, "algo_site": "clearance", "placing": True, "clutter_level": level})
    result = compare_table(pd.DataFrame(rows), "site", by="clutter_level")
    overall = dict(result)["all"]
    assert (overall.a, overall.b, overall.only_b, overall.both) == ("any-reachable", "clearance", 5, 5)
    per_level = {v: c for v, c in result if v != "all"}
    assert per_level[0].difference == 0.0
    assert per_level[1].difference == 1.0
