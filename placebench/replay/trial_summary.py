"""``placebench show``: one trial of a run in words, its stages, products, failure and log."""

from __future__ import annotations

import json
import math
from typing import Any

from placebench.evaluation.trial_row import STAGE_METRIC
from placebench.outcomes import Stage, ending_text
from placebench.replay.run_directory import RunDirectory, RunDirectoryError, TrialId
from placebench.replay.timeline import stage_spans

#: Lines of the trial's log shown (the file has them all).
LOG_LINES = 200


def _value(value: Any) -> str:
    if isinstance(value, float):
        return "-" if math.isnan(value) else f"{value:.3f}"
    return "-" if value is None or value == "" else str(value)


def _stage_table(row: dict[str, Any], facts: dict[str, dict[str, Any]]) -> list[str]:
    lines = [f"  {'stage':<14}{'plug-in':<16}{'wall s':>8}{'sim s':>8}  {'metric':<8}products"]
    for stage in Stage:
        if f"time_{stage.value}" not in row and f"sim_{stage.value}" not in row:
            continue
        metric = STAGE_METRIC.get(stage)
        column = metric.value if metric else ("placing" if stage is Stage.PLACE else "")
        judged = _value(row.get(column)) if column else ""
        product = facts.get(stage.value, {})
        shown = {k: v for k, v in product.items() if k != "ok"}
        lines.append(
            f"  {stage.value:<14}{row.get(f'algo_{stage.value}', '')!s:<16}"
            f"{_value(row.get(f'time_{stage.value}')):>8}{_value(row.get(f'sim_{stage.value}')):>8}  "
            f"{judged:<8}{json.dumps(shown) if shown else ''}"
        )
    return lines


def describe(run: RunDirectory, tid: TrialId, log_lines: int = LOG_LINES) -> str:
    """The text ``placebench show`` prints for a trial.

    Raises:
        RunDirectoryError: If the trial has no row.
    """
    row = run.row(tid)
    facts: dict[str, dict[str, Any]] = {}
    recording_note = "none kept (runs keep failed trials' recordings; --record all keeps every one)"
    if run.recording_path(tid).is_file():
        try:
            recording = run.recording(tid)
            facts = {s.stage: s.facts for s in stage_spans(recording)}
            recording_note = f"{run.recording_path(tid)} ({recording.frames} frames at {recording.rate:g} Hz)"
        except RunDirectoryError as exc:
            recording_note = f"unreadable: {exc}"
    algorithms = ", ".join(f"{k[5:]}={v}" for k, v in sorted(row.items()) if k.startswith("algo_"))
    out = [
        f"{row.get('suite')} {tid} (master seed {row.get('master_seed')}, trial seed {row.get('seed')})",
        f"  object      {row.get('object')} ({row.get('object_class')}), "
        f"held in the {row.get('side')} gripper",
        f"  scene       {row.get('surfaces')} surfaces, clutter level {row.get('clutter_level')} "
        f"({row.get('clutter_placed')} placed)",
        f"  algorithms  {algorithms}",
        f"  verdict     {ending_text(row)}",
    ]
    if row.get("message"):
        out.append(f"  message     {row['message']}")
    if "rotation_deg" in row:
        out.append(
            f"  judge       turned {_value(row.get('rotation_deg'))} deg, rests on "
            f"{row.get('resting_on') or 'nothing'}, clutter moved {_value(row.get('clutter_moved'))} m"
            + (f", robot touched {row['collisions']}" if row.get("collisions") else "")
        )
    if isinstance(row.get("object_struck"), str) and row["object_struck"]:
        out.append(f"  struck      the object, while held, touched {row['object_struck']}")
    out += ["", "stages:", *_stage_table(row, facts), ""]
    out.append(f"recording: {recording_note}")
    for key in ("image_start", "image_end"):
        if row.get(key):
            out.append(f"{key}: {row[key]}")
    log = run.log_path(tid)
    if log.is_file():
        lines = log.read_text(errors="replace").splitlines()
        cut = f", the last {log_lines} of {len(lines)} lines" if len(lines) > log_lines else ""
        out += ["", f"log ({log}{cut}):", *lines[-log_lines:]]
    else:
        out += ["", f"log: none ({log} is missing)"]
    return "\n".join(out)
