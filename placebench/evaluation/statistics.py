"""Rates with confidence intervals."""

from __future__ import annotations

import math
from dataclasses import dataclass

#: z for a two-sided 95 % interval.
Z95 = 1.959963984540054


@dataclass(frozen=True)
class Rate:
    """A success rate with its Wilson 95 % interval.

    Attributes:
        successes: Number of successes.
        trials: Number of trials.
        rate: successes / trials (nan for no trials).
        ci_low: Lower end of the Wilson interval.
        ci_high: Upper end of the Wilson interval.
    """

    successes: int
    trials: int
    rate: float
    ci_low: float
    ci_high: float


def wilson(successes: int, trials: int, z: float = Z95) -> Rate:
    """The Wilson score interval of a binomial proportion."""
    if trials <= 0:
        return Rate(successes, trials, math.nan, math.nan, math.nan)
    if not 0 <= successes <= trials:
        raise ValueError(f"successes must be in [0, {trials}], got {successes}")
    p = successes / trials
    denom = 1.0 + z * z / trials
    center = (p + z * z / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    # At 0 and at every success the bound is exactly 0 or 1; computed, it rounds to 6e-17 above 0
    # or below 1, an interval that leaves out its own rate (the report's error bars refused it).
    low = 0.0 if successes == 0 else max(0.0, center - half)
    high = 1.0 if successes == trials else min(1.0, center + half)
    return Rate(successes, trials, p, low, high)
