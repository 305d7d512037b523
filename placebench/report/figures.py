"""The report's plots (matplotlib, Agg), each returned as PNG bytes to embed in the page."""

from __future__ import annotations

import io
from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")  # no display, no GUI toolkit

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from placebench.evaluation.statistics import wilson


def _png(fig: plt.Figure) -> bytes:
    buf = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return buf.getvalue()


def rate_bars(table: pd.DataFrame, by: str, metric: str, title: str) -> bytes:
    """Success rate per value of ``by`` with Wilson 95 % error bars."""
    rows = []
    for value, frame in table.groupby(by, sort=True):
        v = frame[metric].dropna().astype(bool)
        if len(v):
            r = wilson(int(v.sum()), len(v))
            rows.append((str(value), r.rate, r.rate - r.ci_low, r.ci_high - r.rate, len(v)))
    fig, ax = plt.subplots(figsize=(max(4.0, 0.45 * len(rows) + 2), 3.2))
    if rows:
        names, rates, lo, hi, n = zip(*rows, strict=True)
        x = np.arange(len(rows))
        ax.bar(x, rates, color="#4c72b0", yerr=[lo, hi], capsize=3)
        ax.set_xticks(
            x, [f"{a}\n(n={b})" for a, b in zip(names, n, strict=True)], rotation=45, ha="right", fontsize=7
        )
    ax.set_ylim(0, 1.05)
    ax.set_ylabel(f"{metric} rate")
    ax.set_title(title, fontsize=10)
    return _png(fig)


def failure_bars(counts: pd.Series, title: str) -> bytes:
    """Horizontal bars of failure counts (index: 'stage: reason')."""
    fig, ax = plt.subplots(figsize=(6.0, max(1.6, 0.3 * len(counts) + 0.8)))
    if len(counts):
        ax.barh(range(len(counts)), counts.to_numpy(), color="#c44e52")
        ax.set_yticks(range(len(counts)), [str(i) for i in counts.index], fontsize=8)
        ax.invert_yaxis()
    ax.set_xlabel("trials")
    ax.set_title(title, fontsize=10)
    return _png(fig)


def stage_boxes(table: pd.DataFrame, stages: Sequence[str], title: str) -> bytes:
    """Box plots of each stage's wall time per trial."""
    data = [(s, table[f"time_{s}"].dropna().to_numpy()) for s in stages if f"time_{s}" in table]
    data = [(s, v) for s, v in data if len(v)]
    fig, ax = plt.subplots(figsize=(6.5, 3.0))
    if data:
        ax.boxplot([v for _, v in data], tick_labels=[s for s, _ in data], showfliers=True)
        ax.tick_params(axis="x", labelsize=7, rotation=30)
    ax.set_ylabel("wall seconds")
    ax.set_title(title, fontsize=10)
    return _png(fig)


def trend(
    labels: Sequence[str],
    rates: Sequence[float],
    lows: Sequence[float],
    highs: Sequence[float],
    target: float | None,
    title: str,
) -> bytes:
    """A metric over runs, with its 95 % band and the thesis's target."""
    fig, ax = plt.subplots(figsize=(6.0, 2.8))
    x = np.arange(len(labels))
    ax.fill_between(x, lows, highs, color="#4c72b0", alpha=0.25, label="95 % CI")
    ax.plot(x, rates, "o-", color="#4c72b0", label="rate")
    if target is not None:
        ax.axhline(target, color="#55a868", ls="--", label=f"target {target:.0%}")
    ax.set_xticks(x, list(labels), rotation=30, ha="right", fontsize=7)
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title(title, fontsize=10)
    return _png(fig)
