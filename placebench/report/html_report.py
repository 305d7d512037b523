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

import base64
import html
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from placebench.config import ConfigError
from placebench.evaluation.acceptance import DENOMINATOR_RULE, METRICS
from placebench.evaluation.trial_row import STAGE_TIME_COLUMNS, StageMetric
from placebench.outcomes import Outcome
from placebench.report import figures
from placebench.report.regression import Change, changes, check_same_depth_backend, check_same_version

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
img { max-width: 100%; } pre { background: #f7f7f7; padding: 0.5em; font-size: 0.8em; overflow-x: auto; }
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


def run_file(run_dir: Path, recorded: object, subdir: str) -> Path | None:
    """The file a row names, if it is a file inside the run directory (else None).

    A trials table is data anyone may have edited: a path in it that leads outside the run
    directory (``/etc/passwd``, ``../../secret``) is never read into a report.
    """
    if not isinstance(recorded, str) or not recorded:
        return None
    root = Path(run_dir).resolve()
    given = Path(recorded)
    # Where it was written, or (for a run directory moved since) its name under ``subdir``.
    for candidate in ([given] if given.is_absolute() else []) + [root / subdir / given.name]:
        try:
            resolved = candidate.resolve()
        except OSError:
            continue
        if resolved.is_relative_to(root) and resolved.is_file():
            return resolved
    return None


def _img(png: bytes, alt: str) -> str:
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{base64.b64encode(png).decode()}">'


def _group_key(algorithms: dict[str, str]) -> str:
    return ", ".join(f"{k}={v}" for k, v in sorted(algorithms.items()))


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{x:.1%}"


def acceptance_html(run: RunData) -> str:
    """The acceptance table of one run, every number tagged with its metric and field."""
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
            attrs = (
                f'data-suite="{html.escape(run.suite)}" data-group="{html.escape(key)}" '
                f'data-metric="{html.escape(name)}"'
            )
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
    t = run.table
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


def _trial_rows(frame: pd.DataFrame, run: RunData) -> str:
    cols = [
        c
        for c in (
            "group",
            "trial",
            "object",
            "clutter_level",
            "outcome",
            "failure_stage",
            "failure_reason",
            "time_total",
            "message",
        )
        if c in frame
    ]
    head = "".join(f"<th class='l'>{c}</th>" for c in cols) + "<th class='l'>start / end</th>"
    body = []
    for _, r in frame.iterrows():
        cells = "".join(
            f"<td class='l'>{html.escape(f'{r[c]:.1f}' if c == 'time_total' else str(r[c]))}</td>"
            for c in cols
        )
        images = ""
        for key in ("image_start", "image_end"):
            path = run_file(run.path, r.get(key), "images")
            if path is not None:
                images += _img(path.read_bytes(), key).replace("<img ", "<img width='240' ")
            elif isinstance(r.get(key), str) and r.get(key):
                images += f"<p>({html.escape(key)} not embedded: not a file inside the run directory)</p>"
        body.append(f"<tr>{cells}<td class='l'>{images or '-'}</td></tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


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
            title = f"{metric.name} [{key}]"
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
        f"<td>[{c.ci_low:+.1%}, {c.ci_high:+.1%}]</td>"
        f"<td class='{'reg' if c.regression else ''}' data-regression=\"{html.escape(c.metric)}\">"
        f"{'REGRESSION' if c.regression else 'ok'}</td></tr>"
        for c in found
    )
    return (
        "<table><tr><th class='l'>algorithms</th><th class='l'>metric</th><th>baseline</th><th>current</th>"
        f"<th>difference 95% CI</th><th>verdict</th></tr>{rows}</table>"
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


def build_report(runs: Sequence[RunData], baseline: RunData | None = None) -> tuple[str, list[Change]]:
    """The page, and every metric change of each suite's current run against its baseline."""
    by_suite: dict[str, list[RunData]] = {}
    for r in runs:
        by_suite.setdefault(r.suite, []).append(r)
    body = [
        "<h1>placebench report</h1>",
        f"<p>{len(runs)} result director{'y' if len(runs) == 1 else 'ies'}: "
        + ", ".join(html.escape(r.label) for r in runs)
        + "</p>",
    ]
    found: list[Change] = []
    for suite, history in by_suite.items():
        current = history[-1]
        base = (
            baseline
            if baseline is not None and baseline.suite == suite
            else (history[-2] if len(history) > 1 else None)
        )
        suite_changes = changes(base.summary, current.summary) if base is not None else []
        found += suite_changes
        t = current.table
        body.append(f"<h2>suite {html.escape(suite)}: {html.escape(current.label)}</h2>")
        body.append("<h3>acceptance</h3>" + acceptance_html(current))
        body.append("<h3>success breakdown</h3>" + _breakdowns(current))
        body.append("<h3>failures</h3>" + _failures(current))
        body.append(
            "<h3>time per stage</h3>"
            + _img(figures.stage_boxes(t, STAGES, "wall seconds per stage"), "time per stage")
        )
        if "time_total" in t:
            body.append("<h3>slowest trials</h3>" + _trial_rows(t.nlargest(10, "time_total"), current))
        if "outcome" in t:
            failed = t[t["outcome"] != Outcome.SUCCESS.value]
            body.append("<h3>failed trials</h3>" + _trial_rows(failed.head(30), current))
        body.append("<h3>trends</h3>" + _trends(history))
        label = base.label if base is not None else "none"
        body.append(f"<h3>changes against {html.escape(label)}</h3>" + _changes_html(suite_changes))
        body.append("<h3>configuration and versions</h3>" + _versions(current))
    page = (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>placebench report</title>"
        f"<style>{CSS}</style></head><body>" + "\n".join(body) + "</body></html>"
    )
    return page, found


def write_report(dirs: Sequence[Path], out: Path, baseline: Path | None = None) -> tuple[Path, list[Change]]:
    """Builds the report into ``out/index.html`` and ``out/regressions.txt``.

    Returns:
        The page's path and the changes (regressions are those with ``regression`` set).
    """
    runs = [load_run(d) for d in dirs]
    base = load_run(baseline) if baseline is not None else None
    for suite in {r.suite for r in runs}:
        same = [r for r in runs if r.suite == suite] + (
            [base] if base is not None and base.suite == suite else []
        )
        check_same_version({r.label: r.summary.get("benchmark_version") for r in same})
        check_same_depth_backend({r.label: r.summary.get("depth_backend") for r in same})
    page, found = build_report(runs, base)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "index.html").write_text(page)
    lines = [c.describe() for c in found if c.regression]
    (out / "regressions.txt").write_text("\n".join(lines) + ("\n" if lines else ""))
    return out / "index.html", found
