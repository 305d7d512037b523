"""Typed command-line values: numbers argparse checks before any work starts.

``type=float`` accepts ``nan``, ``inf`` and ``1e9``; these converters accept only what a command
can honour and say what is valid, so ``--time-limit nan`` is a usage error (exit status 2), not
a run that never times out.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable


def bounded_float(
    low: float, high: float = math.inf, *, low_open: bool = False, unit: str = ""
) -> Callable[[str], float]:
    """An argparse ``type``: a finite number in ``[low, high]`` (``(low, high]`` if ``low_open``).

    Args:
        low: Smallest value accepted.
        high: Largest value accepted.
        low_open: Whether ``low`` itself is refused.
        unit: Unit shown in the message ("s", "GiB", "m").
    """
    left = "(" if low_open else "["
    right = "]" if math.isfinite(high) else ")"
    valid = f"a finite number in {left}{low:g}, {high:g}{right}{' ' + unit if unit else ''}"

    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number; expected {valid}") from None
        if not math.isfinite(value) or value < low or value > high or (low_open and value == low):
            raise argparse.ArgumentTypeError(f"{text!r} is out of range; expected {valid}")
        return value

    convert.__name__ = "number"
    return convert


def bounded_int(low: int, high: int | None = None) -> Callable[[str], int]:
    """An argparse ``type``: an integer in ``[low, high]`` (no upper bound if ``high`` is None)."""
    valid = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"

    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer; expected {valid}") from None
        if value < low or (high is not None and value > high):
            raise argparse.ArgumentTypeError(f"{text!r} is out of range; expected {valid}")
        return value

    convert.__name__ = "integer"
    return convert
