"""Result directories: damaged, stray and foreign files, wrong directories, full disks, interruptions."""

from __future__ import annotations

import errno
import json
import logging
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pandas as pd
import pytest

from placebench.evaluation.trial_row import machine_measurements
from placebench.runner import results
from placebench.runner.results import ResultStore
from tests.faults.helpers import CRASHING, cli, copy_run, refused

ROOT = Path(__file__).resolve().parents[2]
RUN = ["run", "--suite", "stable-pose", "--trials", "3", "--workers", "1", "-q"]


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished 3-trial robot-free run, copied by the tests that damage it."""
    out = tmp_path_factory.mktemp("finished") / "run"
    from placebench.cli import main

    assert main([*RUN, "--out", str(out)]) == 0
    return out


def _rows(out: Path) -> pd.DataFrame:
    return pd.read_parquet(out / "trials.parquet")


def test_a_truncated_row_is_quarantined_named_and_run_again(
    finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], caplog: pytest.LogCaptureFixture
) -> None:
    out = copy_run(finished, tmp_path)
    row = out / "rows" / ResultStore.row_name(0, 1)
    row.write_text(row.read_text()[:40])
    with caplog.at_level(logging.WARNING):
        assert cli(capsys, *RUN, "--out", str(out), "--resume").code == 0
    assert f"{row} is damaged" in caplog.text
    assert (out / "rows" / "quarantine" / row.name).is_file()
    pd.testing.assert_frame_equal(
        _rows(out).drop(columns=machine_measurements(_rows(out).columns)),
        _rows(finished).drop(columns=machine_measurements(_rows(finished).columns)),
    )


def test_a_row_of_another_run_under_a_right_name_is_quarantined(
    finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], caplog: pytest.LogCaptureFixture
) -> None:
    out = copy_run(finished, tmp_path)
    row = out / "rows" / ResultStore.row_name(0, 2)
    data = json.loads(row.read_text())
    row.write_text(json.dumps({**data, "master_seed": 99}))
    with caplog.at_level(logging.WARNING):
        assert cli(capsys, *RUN, "--out", str(out), "--resume").code == 0
    assert "a row of suite 'stable-pose' seed 99, not of this run" in caplog.text
    assert set(_rows(out)["master_seed"]) == {0}


@pytest.mark.parametrize(
    ("name", "why"),
    [
        ("notes.json", "not a row file"),
        ("g000-t000099.json", "outside this run (3 trials x 1 groups)"),
        ("g005-t000000.json", "outside this run"),
    ],
)
def test_a_stray_or_out_of_range_file_is_ignored_reported_and_not_counted(
    name: str,
    why: str,
    finished: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    caplog: pytest.LogCaptureFixture,
) -> None:
    out = copy_run(finished, tmp_path)
    stray = out / "rows" / name
    stray.write_text((out / "rows" / ResultStore.row_name(0, 0)).read_text())
    with caplog.at_level(logging.WARNING):
        assert cli(capsys, *RUN, "--out", str(out), "--resume").code == 0
    assert f"{stray}: ignored, {why}" in caplog.text
    assert stray.is_file()  # left where it is
    assert len(_rows(out)) == 3
    assert (
        json.loads((out / "summary.json").read_text())["groups"][0]["metrics"]["stable_pose"]["trials"] == 3
    )


def test_rows_without_their_identity_file_are_refused(
    finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = copy_run(finished, tmp_path)
    (out / "run.json").unlink()
    ran = cli(capsys, *RUN, "--out", str(out), "--resume")
    assert ran.code == 2
    assert "holds trial rows but no run.json" in ran.err


def test_a_damaged_identity_file_is_named(
    finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = copy_run(finished, tmp_path)
    (out / "run.json").write_text("{not json")
    ran = cli(capsys, *RUN, "--out", str(out), "--resume")
    assert ran.code == 2
    assert f"{out / 'run.json'} is damaged" in ran.err


def test_another_run_is_refused_and_a_rerun_needs_resume(
    finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = copy_run(finished, tmp_path)
    ran = cli(capsys, *RUN, "--out", str(out))
    assert ran.code == 2
    assert "already holds a run: pass --resume" in ran.err
    ran = cli(capsys, *RUN, "--seed", "5", "--out", str(out), "--resume")
    assert ran.code == 2
    assert "holds a different run (differs in config, master_seed)" in ran.err


def test_an_output_path_that_is_a_file_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "taken").write_text("x")
    refused(
        capsys, tmp_path / "taken", *RUN, "--out", str(tmp_path / "taken"), match="is a file, not a directory"
    )
    refused(capsys, tmp_path / "x", *RUN, "--out", str(tmp_path / "taken" / "below"), match=r"taken/below")


def test_a_read_only_output_directory_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def read_only(path: Path, data: bytes) -> None:
        raise PermissionError(errno.EROFS, "Read-only file system", str(path))

    monkeypatch.setattr(results, "atomic_write", read_only)
    out = tmp_path / "out"
    refused(capsys, out, *RUN, "--out", str(out), match=r"cannot write to --out .*Read-only file system")


def test_a_full_disk_stops_the_run_keeping_what_is_stored(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    real = ResultStore.add
    calls = []

    def fills_up(self: ResultStore, row: dict[str, object]) -> dict[str, object]:
        calls.append(row)
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, "No space left on device", str(self.rows_dir / "g000-t000001.json"))
        return real(self, row)

    monkeypatch.setattr(ResultStore, "add", fills_up)
    out = tmp_path / "out"
    ran = cli(capsys, *RUN, "--out", str(out))
    assert ran.code == 2
    assert "the disk is full (writing" in ran.err
    assert "1 of 3 trials are stored" in ran.err
    assert "--resume" in ran.err
    assert len(_rows(out)) == 1
    monkeypatch.setattr(ResultStore, "add", real)
    assert cli(capsys, *RUN, "--out", str(out), "--resume").code == 0
    assert sorted(_rows(out)["trial"]) == [0, 1, 2]


def test_a_run_where_every_trial_crashes_is_summarized_and_reported(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    ran = cli(capsys, *RUN, "--algo", f"stable_pose={CRASHING}:Raise", "--out", str(out))
    assert ran.code == 0
    assert "0/3" in ran.out
    summary = json.loads((out / "summary.json").read_text())
    assert summary["groups"][0]["metrics"]["stable_pose"]["successes"] == 0
    report = cli(capsys, "report", str(out), "--out", str(tmp_path / "report"))
    assert report.code == 0
    assert "a bug in a plug-in" in (tmp_path / "report" / "index.html").read_text()


def test_a_damaged_table_is_named_by_report_and_rewritten_by_resume(
    finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = copy_run(finished, tmp_path)
    (out / "trials.parquet").write_bytes(b"PAR1 not really")
    ran = cli(capsys, "report", str(out), "--out", str(tmp_path / "report"))
    assert ran.code == 2
    assert "trials.parquet is damaged" in ran.err
    assert cli(capsys, *RUN, "--out", str(out), "--resume").code == 0
    assert len(_rows(out)) == 3


def _spawn(out: Path, marker: str) -> subprocess.Popen[str]:
    env = {
        **os.environ,
        "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
        "PYTHONPATH": str(ROOT),
        "PB_MARK": marker,
    }
    argv = [*RUN[:-1], "--workers", "2", "--algo", f"stable_pose={CRASHING}:Hang", "--out", str(out), "-q"]
    return subprocess.Popen(
        [sys.executable, "-m", "placebench", *argv],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def _marked(marker: str) -> list[int]:
    """Processes whose environment holds the marker (the runner, its fork server, its trials)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if f"PB_MARK={marker}".encode() in (entry / "environ").read_bytes():
                    found.append(int(entry.name))
            except OSError:
                continue
    return found


def _hung_trials(marker: str) -> list[int]:
    """The marked processes that are trials: children of the run's fork server."""
    marked = set(_marked(marker))
    trials = []
    for pid in marked:
        try:
            status = Path(f"/proc/{pid}/status").read_text()
            parent = int(next(line.split()[1] for line in status.splitlines() if line.startswith("PPid:")))
            if parent in marked and b"forkserver" in Path(f"/proc/{parent}/cmdline").read_bytes():
                trials.append(pid)
        except (OSError, StopIteration, ValueError):
            continue
    return trials


def _running_hung_trials(tmp_path: Path) -> tuple[Path, str, subprocess.Popen[str]]:
    """A runner in its own process with two hung trials running: (out, marker, the runner).

    It waits for the two trial processes themselves (children of the fork server), not for a
    count of processes, which a process forked for an instant (before its exec) can fill.
    """
    out = tmp_path / "out"
    marker = uuid.uuid4().hex
    proc = _spawn(out, marker)
    deadline = time.monotonic() + 120
    while len(_hung_trials(marker)) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)
    time.sleep(1.0)
    assert len(_hung_trials(marker)) == 2, _marked(marker)
    return out, marker, proc


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_ctrl_c_stops_within_2_s_writes_the_summary_and_prints_the_resume_command(tmp_path: Path) -> None:
    out, marker, proc = _running_hung_trials(tmp_path)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < 2.0
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert "interrupted: 0 of 3 trials are stored" in err
    assert f"--out {out} --resume" in err
    assert (out / "summary.json").is_file()
    time.sleep(0.5)
    assert _marked(marker) == []  # no trial process outlives the run


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_no_trial_process_survives_a_kill_9_of_the_runner(tmp_path: Path) -> None:
    _, marker, proc = _running_hung_trials(tmp_path)
    proc.kill()
    proc.communicate(timeout=30)
    deadline = time.monotonic() + 5
    while _marked(marker) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _marked(marker) == []


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (
            ["run", "--suite", "basic", "--trials", "5"],
            "placebench run --suite basic --trials 5 --out OUT --resume",
        ),
        (
            ["-v", "run", "--out", "old", "--set", "a b=1"],
            "placebench -v run --set 'a b=1' --out OUT --resume",
        ),
        (["run", "--out=old", "--resume"], "placebench run --out OUT --resume"),
        (
            ["compare", "--algo", "stable_pose=thesis,bbox"],
            "placebench compare --algo stable_pose=thesis,bbox --out OUT",
        ),
    ],
)
def test_the_resume_command_is_the_command_given(argv: list[str], expected: str) -> None:
    from placebench.cli.runs import _resume_command

    assert _resume_command(Path("OUT"), argv) == expected


def test_a_run_resumed_where_the_depth_backend_differs_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """``auto`` is resolved once per run and is part of its identity: no run mixes backends."""
    from placebench.robot import depth_render

    out = tmp_path / "out"
    monkeypatch.setattr(depth_render, "_GL_AVAILABLE", True)
    assert cli(capsys, *RUN, "--trials", "1", "--out", str(out)).code == 0
    assert 'depth = "render"' in (out / "config.toml").read_text()
    monkeypatch.setattr(depth_render, "_GL_AVAILABLE", False)  # the same command on a machine without GL
    ran = cli(capsys, *RUN, "--trials", "1", "--out", str(out), "--resume")
    assert ran.code == 2
    assert "holds a different run (differs in config)" in ran.err
