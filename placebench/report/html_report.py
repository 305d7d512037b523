"""``placebench report``: one self-contained HTML page from result directories.

The page opens from disk with no server and no network: CSS inline, every plot and trial image
embedded as a PNG data URI, no JavaScript. For each suite among the given directories (oldest
first, the last one is "current"): the acceptance table of the current run (targets vs achieved
with intervals, met or not, per algorithm group), success by object class, object and clutter
level, the failure breakdown by stage and reason, per-stage time box plots, the slowest and the
failed trials with their start/end images, trends of every metric over the runs, regressions
against the previous run (or ``--baseline``), and the resolved configuration and versions.

Numbers on the page carry ``data-suite``, ``data-group``, ``data-metric`` and ``data-field``
attributes, so tests (and scripts) can read them back and check them against summary.json.
"""

from __future__ import annotations

import html
import json
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import pandas as pd

from placebench.config import ConfigError
from placebench.evaluation.acceptance import DENOMINATOR_RULE, METRICS
from placebench.evaluation.failure_breakdown import format_strikes
from placebench.evaluation.trial_row import STAGE_TIME_COLUMNS, StageMetric
from placebench.outcomes import Outcome
from placebench.pipeline.algorithms import Algorithms
from placebench.report import figures
from placebench.report.paired_gate import run_changes
from placebench.report.regression import Change, check_same_depth_backend, check_same_version
from placebench.report.trial_media import MediaBudget, img_tag, run_file, trial_rows

__all__ = ["RunData", "build_report", "load_run", "run_file", "write_report"]

STAGES = STAGE_TIME_COLUMNS
#: The per-trial success column of the whole pipeline.
PLACING = StageMetric.PLACING.value

CSS = """
body { font-family: sans-serif; margin: 1.5em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; margin-top: 2em; }
h3 { font-size: 1.05em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.85em; }
td, th { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }
th { background: #eee; } td.l, th.l { text-align: left; }
.met { background: #dff0d8; } .notmet { background: #f2dede; } .reg { color: #a94442; font-weight: bold; }
img, video { max-width: 100%; vertical-align: top; margin: 1px; } .note, .baseline { font-size: 0.9em; }
pre { background: #f7f7f7; padding: 0.5em; font-size: 0.8em; overflow-x: auto; }
"""


@dataclass(frozen=True)
class RunData:
    """One result directory.

    Attributes:
        path: The directory.
        label: Its name on the page.
        table: trials.parquet.
        summary: summary.json.
        config: config.toml's text.
    """

    path: Path
    label: str
    table: pd.DataFrame
    summary: dict[str, Any]
    config: str

    @property
    def suite(self) -> str:
        """The suite."""
        return str(self.summary["suite"])


def load_run(path: Path) -> RunData:
    """Reads a result directory.

    Raises:
        ConfigError: If it is not one (naming what is missing).
    """
    path = Path(path)
    missing = [n for n in ("trials.parquet", "summary.json") if not (path / n).is_file()]
    if missing:
        raise ConfigError(f"{path} is not a placebench result directory: no {', '.join(missing)}")
    config = (path / "config.toml").read_text() if (path / "config.toml").is_file() else ""
    try:
        summary = json.loads((path / "summary.json").read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ConfigError(
            f"{path / 'summary.json'} is damaged ({exc}); rerun with --resume to rewrite it"
        ) from None
    if not isinstance(summary, dict) or not {"suite", "groups"} <= set(summary):
        raise ConfigError(f"{path / 'summary.json'} is not a placebench summary (no suite or groups)")
    try:
        table = pd.read_parquet(path / "trials.parquet")
    except (OSError, ValueError) as exc:
        raise ConfigError(
            f"{path / 'trials.parquet'} is damaged ({type(exc).__name__}); rerun with --resume to rewrite it"
        ) from None
    return RunData(path, path.name, table, summary, config)


def _img(png: bytes, alt: str) -> str:
    return img_tag(png, alt)


def _group_key(algorithms: dict[str, str]) -> str:
    return ", ".join(f"{k}={v}" for k, v in sorted(algorithms.items()))


def _short_key(key: str) -> str:
    """A group's algorithms as a title: only the choices that differ from the thesis defaults."""
    defaults = {f"{k}={v}" for k, v in Algorithms().as_dict().items()}
    chosen = [c for c in key.split(", ") if c and c not in defaults and not c.endswith("=-")]
    return ", ".join(chosen) or "thesis defaults"


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{x:.1%}"


def acceptance_html(run: RunData, current: bool = True) -> str:
    """The acceptance table of one run, every number tagged with its metric and field.

    The current run's numbers carry ``data-suite``; an earlier run's carry ``data-run`` (its label)
    instead, so that a reader of the current numbers never mixes the two.
    """
    labels = {m.name: m.label for m in METRICS}
    parts = []
    for group in run.summary["groups"]:
        key = _group_key(group["algorithms"])
        parts.append(f"<h3>{html.escape(key)}</h3>")
        parts.append(
            "<table><tr><th class='l'>metric</th><th>successes</th><th>trials</th><th>rate</th>"
            "<th>95% CI</th><th>target</th><th>met</th><th class='l'>trials counted</th></tr>"
        )
        for name, m in group["metrics"].items():
            which = (
                f'data-suite="{html.escape(run.suite)}"'
                if current
                else f'data-run="{html.escape(run.label)}"'
            )
            attrs = f'{which} data-group="{html.escape(key)}" data-metric="{html.escape(name)}"'
            cls = "" if m["met"] is None else ("met" if m["met"] else "notmet")
            met = "-" if m["met"] is None else ("yes" if m["met"] else "no")
            parts.append(
                f"<tr class='{cls}'><td class='l'>{html.escape(labels.get(name, name))}</td>"
                f'<td {attrs} data-field="successes">{m["successes"]}</td>'
                f'<td {attrs} data-field="trials">{m["trials"]}</td>'
                f'<td {attrs} data-field="rate">{_pct(m["rate"])}</td>'
                f'<td {attrs} data-field="ci">[{_pct(m["ci_low"])}, {_pct(m["ci_high"])}]</td>'
                f'<td {attrs} data-field="target">{_pct(m["target"])}</td>'
                f'<td {attrs} data-field="met">{met}</td>'
                f"<td class='l'>{html.escape(str(m.get('denominator', '')))}</td></tr>"
            )
        parts.append("</table>")
    parts.append(f"<p>Denominators (benchmark version 2): {html.escape(DENOMINATOR_RULE)}.</p>")
    return "\n".join(parts)


def _breakdowns(run: RunData) -> str:
    t = run.table
    if PLACING in t and t[PLACING].notna().any():
        metric = PLACING
    elif "stable_pose" in t:
        metric = "stable_pose"
    else:
        return ""
    parts = []
    for column, title in (
        ("object_class", "object class"),
        ("object", "object"),
        ("clutter_level", "clutter level"),
    ):
        if column in t and t[column].notna().any() and t[column].nunique() > 0:
            parts.append(f"<h3>{metric} by {title}</h3>")
            parts.append(
                _img(figures.rate_bars(t, column, metric, f"{metric} by {title}"), f"{metric} by {title}")
            )
    return "\n".join(parts)


def _failures(run: RunData) -> str:
    """The failures table and figure, then the trials whose held object struck the scene."""
    t = run.table
    strikes = format_strikes(t)
    return _failure_table(t) + "".join(
        f"<p data-strikes>{html.escape(line)}</p>" for line in strikes.splitlines()
    )


def _failure_table(t: pd.DataFrame) -> str:
    failed = t[t["outcome"] != Outcome.SUCCESS.value] if "outcome" in t else t.iloc[0:0]
    if not len(failed):
        return "<p>No failed trials.</p>"
    counts = (failed["failure_stage"].fillna("") + ": " + failed["failure_reason"].fillna("")).value_counts()
    rows = "".join(
        f"<tr><td class='l'>{html.escape(str(k))}</td>"
        f'<td data-failure="{html.escape(str(k))}">{v}</td></tr>'
        for k, v in counts.items()
    )
    return f"<table><tr><th class='l'>stage: reason</th><th>trials</th></tr>{rows}</table>" + _img(
        figures.failure_bars(counts, "failures by stage and reason"), "failures by stage and reason"
    )


def _trends(runs: Sequence[RunData]) -> str:
    if len(runs) < 2:
        return "<p>One run only: trends need several result directories.</p>"
    parts = []
    labels = [r.label for r in runs]
    keys = {_group_key(g["algorithms"]) for g in runs[-1].summary["groups"]}
    targets = {m.name: m.target for m in METRICS}
    for key in sorted(keys):
        for metric in METRICS:
            series = []
            for r in runs:
                g = next((g for g in r.summary["groups"] if _group_key(g["algorithms"]) == key), None)
                m = g["metrics"].get(metric.name) if g else None
                series.append(m)
            if not any(series):
                continue
            rate = [s["rate"] if s else float("nan") for s in series]
            low = [s["ci_low"] if s else float("nan") for s in series]
            high = [s["ci_high"] if s else float("nan") for s in series]
            title = f"{metric.label}: {_short_key(key)}"
            parts.append(
                _img(figures.trend(labels, rate, low, high, targets[metric.name], title), f"trend {title}")
            )
    return "\n".join(parts)


def _changes_html(found: list[Change]) -> str:
    if not found:
        return "<p>No metric to compare against a baseline.</p>"
    rows = "".join(
        f"<tr class='{'notmet' if c.regression else ''}'><td class='l'>{html.escape(c.algorithms)}</td>"
        f"<td class='l'>{html.escape(c.metric)}</td><td>{_pct(c.baseline)}</td><td>{_pct(c.current)}</td>"
        f"<td>[{c.ci_low:+.1%}, {c.ci_high:+.1%}]</td><td class='l'>{html.escape(c.test)}</td>"
        f"<td class='{'reg' if c.regression else ''}' data-regression=\"{html.escape(c.metric)}\">"
        f"{'REGRESSION' if c.regression else 'ok'}</td></tr>"
        for c in found
    )
    return (
        "<table><tr><th class='l'>algorithms</th><th class='l'>metric</th><th>baseline</th><th>current</th>"
        f"<th>difference 95% CI</th><th class='l'>test</th><th>verdict</th></tr>{rows}</table>"
    )


def _versions(run: RunData) -> str:
    cols = [
        c
        for c in (
            "placebench_version",
            "mujoco_version",
            "python_version",
            "git_revision",
            "benchmark_version",
        )
        if c in run.table
    ]
    items = "".join(
        f"<li>{c}: {html.escape(', '.join(sorted({str(v) for v in run.table[c].dropna()})))}</li>"
        for c in cols
    )
    return f"<ul>{items}</ul><pre>{html.escape(run.config)}</pre>"


def _suite_section(
    history: Sequence[RunData], base: RunData | None, chosen: str, budget: MediaBudget | None
) -> tuple[list[str], list[Change]]:
    """A suite's part of the page: the current run in full, every earlier run's acceptance table."""
    current = history[-1]
    suite_changes = run_changes(base, current) if base is not None else []
    t = current.table
    body = [f"<h2>suite {html.escape(current.suite)}: {html.escape(current.label)} (current)</h2>"]
    why = {"given": "given with --baseline", "previous": "the run before the current one"}.get(chosen, "")
    body.append(
        f"<p class='baseline'>Baseline: <b>{html.escape(base.label)}</b> ({why}).</p>"
        if base is not None
        else "<p class='baseline'>Baseline: none (one run of this suite and no --baseline).</p>"
    )
    body.append("<h3>acceptance</h3>" + acceptance_html(current))
    body.append("<h3>success breakdown</h3>" + _breakdowns(current))
    body.append("<h3>failures</h3>" + _failures(current))
    body.append(
        "<h3>time per stage</h3>"
        + _img(figures.stage_boxes(t, STAGES, "wall seconds per stage"), "time per stage")
    )
    if "time_total" in t:
        body.append("<h3>slowest trials</h3>" + trial_rows(t.nlargest(10, "time_total"), current.path))
    if "outcome" in t:
        failed = t[t["outcome"] != Outcome.SUCCESS.value]
        body.append("<h3>failed trials</h3>" + trial_rows(failed.head(30), current.path, budget))
    body.append("<h3>trends</h3>" + _trends(history))
    label = base.label if base is not None else "none"
    body.append(f"<h3>changes against {html.escape(label)}</h3>" + _changes_html(suite_changes))
    body.append("<h3>configuration and versions</h3>" + _versions(current))
    for earlier in reversed(history[:-1]):
        body.append(
            f"<h3>earlier run {html.escape(earlier.label)}: acceptance</h3>" + acceptance_html(earlier, False)
        )
    return body, suite_changes


def build_report(
    runs: Sequence[RunData], baseline: RunData | None = None, budget: MediaBudget | None = None
) -> tuple[str, list[Change]]:
    """The page, and every metric change of each suite's current run against its baseline.

    Args:
        runs: The result directories, oldest first; the last of each suite is its current run.
        baseline: The run each suite's current run is compared with (``--baseline``; default: the
            suite's previous run).
        budget: The failed trials' clips (None: no clips, only stills and images).
    """
    by_suite: dict[str, list[RunData]] = {}
    for r in runs:
        by_suite.setdefault(r.suite, []).append(r)
    body = [
        "<h1>placebench report</h1>",
        f"<p>{len(runs)} result director{'y' if len(runs) == 1 else 'ies'}: "
        + ", ".join(html.escape(f"{r.label} ({r.suite})") for r in runs)
        + "</p>",
    ]
    found: list[Change] = []
    for suite, history in by_suite.items():
        given = baseline is not None and baseline.suite == suite
        base = baseline if given else (history[-2] if len(history) > 1 else None)
        part, suite_changes = _suite_section(history, base, "given" if given else "previous", budget)
        body += part
        found += suite_changes
    page = (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>placebench report</title>"
        f"<style>{CSS}</style></head><body>" + "\n".join(body) + "</body></html>"
    )
    return page, found


def write_report(
    dirs: Sequence[Path],
    out: Path,
    baseline: Path | None = None,
    labels: Sequence[str] | None = None,
    budget: MediaBudget | None = None,
) -> tuple[Path, list[Change]]:
    """Builds the report into ``out/index.html`` and ``out/regressions.txt``.

    Args:
        dirs: The result directories, oldest first.
        out: The report's directory.
        baseline: A result directory to compare each suite's current run with.
        labels: Each directory's name on the page and on the trends' axes (default: its name).
        budget: The failed trials' clips (default :class:`MediaBudget`; ``MediaBudget(clips=0)``
            for none).

    Returns:
        The page's path and the changes (regressions are those with ``regression`` set).
    """
    runs = [load_run(d) for d in dirs]
    if labels is not None:
        runs = [replace(r, label=label) for r, label in zip(runs, labels, strict=True)]
    base = load_run(baseline) if baseline is not None else None
    for suite in {r.suite for r in runs}:
        same = [r for r in runs if r.suite == suite] + (
            [base] if base is not None and base.suite == suite else []
        )
        check_same_version({r.label: r.summary.get("benchmark_version") for r in same})
        check_same_depth_backend({r.label: r.summary.get("depth_backend") for r in same})
    page, found = build_report(runs, base, budget if budget is not None else MediaBudget())
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "index.html").write_text(page)
    lines = [c.describe() for c in found if c.regression]
    (out / "regressions.txt").write_text("\n".join(lines) + ("\n" if lines else ""))
    return out / "index.html", found
