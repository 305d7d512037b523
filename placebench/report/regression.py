"""Regression detection between two runs of a suite.

A metric regresses when its drop is larger than its intervals allow: the 95 % interval of the
difference of the two independent rates (Newcombe's hybrid score interval, built from the two
Wilson intervals) lies entirely below zero. A change inside the noise of the trial counts is not
flagged, whatever its sign.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from placebench.evaluation.statistics import wilson
from placebench.exceptions import VersionMismatchError


@dataclass(frozen=True)
class Change:
    """A metric's change from a baseline run to a new run.

    Attributes:
        suite: The suite.
        algorithms: The algorithm group, as ``stage=name`` text.
        metric: The metric.
        baseline: The baseline's rate.
        current: The new rate.
        ci_low: Lower end of the difference's 95 % interval (current - baseline).
        ci_high: Upper end.
        regression: Whether it is a significant drop.
        paired_trials: Trials compared one by one (the runs hold the same trials,
            :mod:`placebench.report.paired_gate`); 0 where the two rates were compared as
            independent samples (Newcombe's interval).
        p_value: The exact McNemar p-value of a paired comparison (None otherwise).
    """

    suite: str
    algorithms: str
    metric: str
    baseline: float
    current: float
    ci_low: float
    ci_high: float
    regression: bool
    paired_trials: int = 0
    p_value: float | None = None

    @property
    def test(self) -> str:
        """Which comparison decided the verdict, as text."""
        if self.paired_trials and self.p_value is not None:
            return f"paired on {self.paired_trials} trials, McNemar p = {self.p_value:.2g}"
        return "independent rates (Newcombe)"

    def describe(self) -> str:
        """One line of text."""
        return (
            f"{self.suite} [{self.algorithms}] {self.metric}: {self.baseline:.1%} -> {self.current:.1%} "
            f"(difference {self.current - self.baseline:+.1%}, "
            f"95% CI [{self.ci_low:+.1%}, {self.ci_high:+.1%}], {self.test})"
        )


def newcombe(s1: int, n1: int, s2: int, n2: int) -> tuple[float, float]:
    """95 % interval of p1 - p2 for independent proportions (Newcombe's method 10)."""
    a, b = wilson(s1, n1), wilson(s2, n2)
    d = a.rate - b.rate
    low = d - math.sqrt((a.rate - a.ci_low) ** 2 + (b.ci_high - b.rate) ** 2)
    high = d + math.sqrt((a.ci_high - a.rate) ** 2 + (b.rate - b.ci_low) ** 2)
    return low, high


def _groups(summary: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {
        ", ".join(f"{k}={v}" for k, v in sorted(g["algorithms"].items())): g["metrics"]
        for g in summary["groups"]
    }


def check_same_version(versions: dict[str, Any]) -> None:
    """Refuses to compare results of different benchmark versions.

    Args:
        versions: ``{label: benchmark_version}`` of the results to be compared.

    Raises:
        VersionMismatchError: Naming each result's version.
    """
    if len(set(versions.values())) > 1:
        listed = ", ".join(f"{label}: version {v}" for label, v in versions.items())
        raise VersionMismatchError(
            f"cannot compare results of different benchmark versions ({listed}): their success "
            "definitions differ; re-run the older results with this placebench, or compare each "
            "version's results among themselves"
        )


def check_same_depth_backend(backends: dict[str, Any]) -> None:
    """Refuses to compare results whose head Kinect depth came from different backends.

    Rendered and ray-cast depth agree to 1e-7 m but not bit for bit, so single trials differ
    (3 of 100 placing verdicts on ``basic``): a change between them is the backend's, not the
    algorithm's. Results without the record (older summaries, robot-free suites) are not checked.

    Args:
        backends: ``{label: summary["depth_backend"]}`` (a list of backend names) per result.

    Raises:
        VersionMismatchError: Naming each result's backend.
    """
    known = {label: tuple(b) for label, b in backends.items() if b}
    if len(set(known.values())) > 1:
        listed = ", ".join(f"{label}: {'+'.join(b)}" for label, b in known.items())
        raise VersionMismatchError(
            f"cannot compare results measured with different depth backends ({listed}); re-run one "
            "of them with --set sensors.depth=render or =raycast"
        )


def check_comparable(baseline: dict[str, Any], current: dict[str, Any]) -> None:
    """Checks that two summaries' runs may be compared at all.

    Raises:
        VersionMismatchError: If they are of different benchmark versions or depth backends.
    """
    check_same_version(
        {"baseline": baseline.get("benchmark_version"), "current": current.get("benchmark_version")}
    )
    check_same_depth_backend(
        {"baseline": baseline.get("depth_backend"), "current": current.get("depth_backend")}
    )


def changes(baseline: dict[str, Any], current: dict[str, Any]) -> list[Change]:
    """Every metric present in both summaries, with its change.

    Raises:
        VersionMismatchError: If the two summaries are of different benchmark versions or depth
            backends (:func:`check_comparable`).
    """
    check_comparable(baseline, current)
    out = []
    base = _groups(baseline)
    for key, metrics in _groups(current).items():
        if key not in base:
            continue
        for name, m in metrics.items():
            b = base[key].get(name)
            if not b or not m["trials"] or not b["trials"]:
                continue
            low, high = newcombe(m["successes"], m["trials"], b["successes"], b["trials"])
            out.append(Change(current["suite"], key, name, b["rate"], m["rate"], low, high, bool(high < 0.0)))
    return out


def regressions(baseline: dict[str, Any], current: dict[str, Any]) -> list[Change]:
    """The significant drops."""
    return [c for c in changes(baseline, current) if c.regression]
