"""The acceptance metrics of a run: rates with Wilson intervals against the thesis's targets.

``summarize`` turns a trials table (one row per trial, see :func:`placebench.runner.trial.run_trial`)
into the run's ``summary.json`` (README, "Running suites"): one group per combination of algorithms, each
metric with successes, trials, rate, ci_low, ci_high, target (None where the thesis set none)
and met. Benchmark version 2's denominators: a metric counts every trial in which its stage started (the
column is set then); an error, timeout, crash or invalid output inside the stage is a failure
of that metric (:data:`DENOMINATOR_RULE`); each summary entry says which trials it counts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import pandas as pd

from placebench.constants import BENCHMARK_VERSION, THESIS_TARGETS
from placebench.evaluation.statistics import wilson
from placebench.evaluation.trial_row import StageMetric
from placebench.pipeline.algorithms import Algorithms
from placebench.scene.object_definition import ObjectClass


@dataclass(frozen=True)
class Metric:
    """One acceptance metric.

    Attributes:
        name: Its name in summary.json.
        column: The trials-table column of per-trial success.
        target: The thesis's target rate (None where it set none).
        object_class: Restrict to rows of this object class ("" for all).
        label: Human-readable name.
        denominator: Which trials count (benchmark version 2: every trial where the stage
            started; an error, timeout or invalid output inside it is a failure, never dropped).
    """

    name: str
    column: str
    target: float | None
    object_class: str = ""
    label: str = ""
    denominator: str = ""


_S = StageMetric
_T = THESIS_TARGETS

_SURFACE, _MODEL, _POSE = _S.SURFACE_DETECTION.value, _S.OBJECT_MODEL.value, _S.STABLE_POSE.value
_APPROACH, _PLACING = _S.BASE_APPROACH.value, _S.PLACING.value
_SIMPLE, _COMPLEX = ObjectClass.SIMPLE.value, ObjectClass.COMPLEX.value

#: The metrics, in the order of the thesis's acceptance criteria:
#: (name, column, target, object class, label, denominator).
METRICS: tuple[Metric, ...] = tuple(
    Metric(*row)
    for row in (
        (_SURFACE, _SURFACE, _T.surface_detection, "", "surface found", "every trial whose search started"),
        (_MODEL, _MODEL, _T.object_model, "", "object model obtained", "every trial whose scan started"),
        (_POSE, _POSE, _T.stable_pose, "", "stable pose right", "every trial where a model was obtained"),
        (_APPROACH, _APPROACH, None, "", "base approach", "every trial whose approach started"),
        (_PLACING, _PLACING, None, "", "placing (all)", "every trial"),
        ("placing_simple", _PLACING, _T.placing_simple, _SIMPLE, "placing simple", "simple-object trials"),
        (
            "placing_complex",
            _PLACING,
            _T.placing_complex,
            _COMPLEX,
            "placing complex",
            "complex-object trials",
        ),
    )
)

#: The rule behind every denominator, said wherever rates are shown.
DENOMINATOR_RULE = (
    "each metric counts every trial in which its stage started; an error, timeout, crash or "
    "invalid output inside the stage is a failure of that metric, never left out"
)


def algorithm_columns(table: pd.DataFrame) -> list[str]:
    """The ``algo_<stage>`` columns of a trials table."""
    return [c for c in table.columns if c.startswith("algo_")]


def rate_entry(successes: int, trials: int, target: float | None) -> dict[str, Any]:
    """One metric's summary entry."""
    r = wilson(successes, trials)
    met = None if target is None or trials == 0 else bool(r.rate >= target - 1e-12)
    return {
        "successes": successes,
        "trials": trials,
        "rate": None if math.isnan(r.rate) else r.rate,
        "ci_low": None if math.isnan(r.ci_low) else r.ci_low,
        "ci_high": None if math.isnan(r.ci_high) else r.ci_high,
        "target": target,
        "met": met,
    }


def metrics_of(frame: pd.DataFrame) -> dict[str, dict[str, Any]]:
    """Every exercised metric of one group of rows."""
    out: dict[str, dict[str, Any]] = {}
    for m in METRICS:
        if m.column not in frame:
            continue
        if m.object_class and "object_class" not in frame:
            continue  # no trial got as far as its scene: the object class is unknown
        rows = frame if not m.object_class else frame[frame["object_class"] == m.object_class]
        values = rows[m.column].dropna()
        if len(values) == 0:
            continue
        out[m.name] = {
            **rate_entry(int(values.astype(bool).sum()), len(values), m.target),
            "denominator": m.denominator,
        }
    return out


def summarize(table: pd.DataFrame, suite: str) -> dict[str, Any]:
    """The summary.json of a run (see the module docstring)."""
    groups: list[dict[str, Any]] = []
    cols = algorithm_columns(table)
    if len(table) and cols:
        for key, frame in table.groupby(cols, sort=False, dropna=False):
            names = key if isinstance(key, tuple) else (key,)
            algorithms = {c.removeprefix("algo_"): str(v) for c, v in zip(cols, names, strict=True)}
            outcomes = frame["outcome"].value_counts().to_dict() if "outcome" in frame else {}
            stack = (
                ",".join(dict.fromkeys(str(s) for s in frame["stack"].dropna())) if "stack" in frame else ""
            )
            groups.append(
                {
                    **({"stack": stack} if stack else {}),
                    "algorithms": algorithms,
                    "metrics": metrics_of(frame),
                    "trials": len(frame),
                    "outcomes": {str(k): int(v) for k, v in outcomes.items()},
                }
            )
    backends = (
        sorted(str(b) for b in table["depth_backend"].dropna().unique()) if "depth_backend" in table else []
    )
    return {
        "benchmark_version": BENCHMARK_VERSION,
        "suite": suite,
        "depth_backend": backends,
        "groups": groups,
    }


def acceptance_table(summary: dict[str, Any]) -> str:
    """The terminal table: every metric per group, with its target and whether it is met."""
    lines: list[str] = []
    labels = {m.name: m.label for m in METRICS}
    for group in summary["groups"]:
        defaults = Algorithms().as_dict()
        chosen = [f"{k}={v}" for k, v in group["algorithms"].items() if defaults.get(k) != v]
        stack = f"stack {group['stack']}: " if group.get("stack") else ""
        lines.append(f"{stack}algorithms: {', '.join(chosen) or 'the thesis defaults'}")
        lines.append(f"  {'metric':24s} {'successes':>11s} {'rate':>7s} {'95% CI':>17s} {'target':>7s}  met")
        for name, m in group["metrics"].items():
            rate = "-" if m["rate"] is None else f"{m['rate']:.1%}"
            ci = "-" if m["ci_low"] is None else f"[{m['ci_low']:.1%}, {m['ci_high']:.1%}]"
            target = "-" if m["target"] is None else f"{m['target']:.0%}"
            met = "-" if m["met"] is None else ("yes" if m["met"] else "NO")
            lines.append(
                f"  {labels.get(name, name):24s} {m['successes']:5d}/{m['trials']:<5d} {rate:>7s} {ci:>17s} "
                f"{target:>7s}  {met}"
            )
    lines.append(f"denominators: {DENOMINATOR_RULE} (see summary.json)")
    return "\n".join(lines)
