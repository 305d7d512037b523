"""Plug-ins that cannot load are refused before a run; plug-ins that misbehave in a trial are data."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from placebench import plugins
from tests.faults.helpers import CRASHING, FAULTY, cli, refused


def _module(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str, text: str) -> str:
    (tmp_path / f"{name}.py").write_text(text)
    monkeypatch.syspath_prepend(str(tmp_path))
    return name


LOADING = {
    "no such module": (
        None,
        "nowhere_at_all:Thing",
        r"cannot load stable_pose plug-in .*No module named 'nowhere_at_all'",
    ),
    "syntax error": ("def broken(:\n", "syntax_broken:Thing", r"syntax_broken\.py, line 1: syntax error"),
    "raises at import": (
        "raise RuntimeError('no licence server')\n",
        "import_raises:Thing",
        r"raised RuntimeError: no licence",
    ),
    "no such class": (
        "class Other: pass\n",
        "no_class:Thing",
        r"module 'no_class' has no 'Thing'; its classes: Other",
    ),
    "not a plug-in class": (
        None,
        f"{FAULTY}:NotAPlugin",
        r"'tests\.plugins\.faulty:NotAPlugin' is not a subclass of",
    ),
    "malformed name": (None, "tests.plugins.faulty:", r"must be package\.module:ClassName"),
}


@pytest.mark.parametrize("case", list(LOADING))
def test_a_plug_in_that_cannot_load_is_named_before_any_trial(
    case: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    text, name, match = LOADING[case]
    if text is not None:
        _module(tmp_path, monkeypatch, name.split(":")[0], text)
    out = tmp_path / "out"
    refused(
        capsys,
        out,
        "run",
        "--algo",
        f"stable_pose={name}",
        "--trials",
        "1",
        "--out",
        str(out),
        "-q",
        match=match,
    )


def test_a_missing_optional_dependency_is_named_before_any_trial(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    real = plugins.importlib.util.find_spec
    monkeypatch.setattr(plugins.importlib.util, "find_spec", lambda m: None if m == "ompl" else real(m))
    out = tmp_path / "out"
    refused(
        capsys,
        out,
        *["run", "--algo", "planner=ompl-rrtconnect", "--trials", "1", "--out", str(out), "-q"],
        match=r"planner plug-in 'ompl-rrtconnect' needs 'ompl', which is not installed: pip install ompl",
    )


#: Stable-pose plug-ins that misbehave inside a robot-free trial, and the row each must leave.
MISBEHAVING = {
    "raises": (f"{CRASHING}:Raise", "error", "", r"ValueError: a bug in a plug-in"),
    "returns a string": (f"{FAULTY}:ReturnsString", "failure", "invalid_output", r"list|str"),
    "returns NaN": ("tests.plugins.scenarios:NanPose", "failure", "invalid_output", r"(?i)nan|finite"),
    "returns nothing": (f"{FAULTY}:ReturnsNothing", "failure", "", r"."),
    "hangs": (f"{CRASHING}:Hang", "error", "timeout", r"killed after the 3 s time limit"),
    "segfaults": (f"{CRASHING}:Segfault", "error", "error", r"crashed \(SIGSEGV\)"),
    "calls sys.exit": (f"{FAULTY}:Exits", "error", "error", r"SystemExit"),
    "calls os._exit": (f"{FAULTY}:HardExit", "error", "error", r"exited with status 7"),
    "eats memory": (f"{CRASHING}:Hog", "error", "error", r"MemoryError|out of memory"),
}


@pytest.mark.parametrize("case", list(MISBEHAVING))
def test_a_misbehaving_plug_in_is_a_row_with_its_stage_and_reason(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    name, outcome, reason, message = MISBEHAVING[case]
    out = tmp_path / "out"
    argv = [
        "run",
        "--suite",
        "stable-pose",
        "--trials",
        "1",
        "--workers",
        "1",
        "--algo",
        f"stable_pose={name}",
    ]
    ran = cli(capsys, *argv, "--time-limit", "3", "--memory-limit", "2", "--out", str(out), "-q")
    assert ran.code == 0, ran.err
    table = pd.read_parquet(out / "trials.parquet")
    assert len(table) == 1
    row = table.iloc[0]
    assert row["outcome"] == outcome, row.to_dict()
    assert row["failure_stage"] == "stable_pose", row.to_dict()
    if reason:
        assert row["failure_reason"] == reason, row.to_dict()
    assert pd.Series([row["message"]]).str.contains(message).all(), row["message"]
    summary = json.loads((out / "summary.json").read_text())
    metric = summary["groups"][0]["metrics"]["stable_pose"]
    assert (metric["successes"], metric["trials"]) == (0, 1)  # in the denominator, never left out
    assert "stable pose right" in ran.out  # the terminal table renders with zero successes
