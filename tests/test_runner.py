"""The trial runner: isolation, atomic resumable results, determinism across worker counts, bad input."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from placebench.cli import main
from placebench.config import ConfigError, load_suite
from placebench.constants import BENCHMARK_VERSION
from placebench.evaluation.trial_row import machine_measurements
from placebench.exceptions import InvalidChoiceError
from placebench.runner import isolation
from placebench.runner.isolation import TrialLimits
from placebench.runner.progress import format_progress
from placebench.runner.suite_runner import RunOptions, algorithm_groups, run_suite
from placebench.runner.trial_spec import TrialSpec

ROOT = Path(__file__).resolve().parents[1]
CRASHING = "tests.plugins.crashing"


def comparable(table: pd.DataFrame) -> pd.DataFrame:
    """The table without the columns that measure the machine (they differ from run to run)."""
    drop = machine_measurements(table.columns)
    return table.drop(columns=drop).sort_values(["group", "trial"]).reset_index(drop=True)


def test_the_same_seed_gives_the_same_trials_with_1_or_2_workers(tmp_path: Path) -> None:
    tables = []
    for workers in (1, 2):
        result = run_suite(
            RunOptions("stable-pose", tmp_path / f"w{workers}", trials=8, workers=workers, master_seed=3)
        )
        tables.append(comparable(result.table))
        # Each trial's own CPU seconds: a machine measurement, at most its wall time (one thread).
        cpu, wall = result.table["cpu_total"], result.table["time_total"]
        assert ((cpu > 0) & (cpu <= wall + 0.5)).all()
    pd.testing.assert_frame_equal(tables[0], tables[1])
    assert len(tables[0]) == 8


@pytest.mark.slow
def test_whole_pipeline_trials_are_identical_with_1_or_2_workers(tmp_path: Path) -> None:
    tables = [
        comparable(run_suite(RunOptions("basic", tmp_path / f"w{w}", trials=2, workers=w)).table)
        for w in (1, 2)
    ]
    pd.testing.assert_frame_equal(tables[0], tables[1])
    assert set(tables[0]["outcome"]) <= {"success", "failure"}


def test_crashes_hangs_memory_and_exceptions_are_recorded_and_the_rest_completes(tmp_path: Path) -> None:
    algos = ",".join(["thesis", *(f"{CRASHING}:{c}" for c in ("Segfault", "Hang", "Raise", "Hog"))])
    result = run_suite(
        RunOptions(
            "stable-pose",
            tmp_path,
            trials=2,
            workers=2,
            algorithms=(f"stable_pose={algos}",),
            limits=TrialLimits(time_limit=8.0, memory_limit=3 * 1024**3),
        )
    )
    table = result.table
    assert len(table) == 10
    by = {name.rsplit(":", 1)[-1]: frame for name, frame in table.groupby("algo_stable_pose")}
    assert set(by["thesis"]["outcome"]) <= {"success", "failure"}
    assert by["thesis"]["stable_pose"].notna().all()
    segfault = by["Segfault"]
    assert (segfault["outcome"] == "error").all()
    assert segfault["message"].str.contains("SIGSEGV").all()
    hang = by["Hang"]
    assert (hang["failure_reason"] == "timeout").all()
    assert hang["message"].str.contains("8 s time limit").all()
    assert (by["Raise"]["outcome"] == "error").all()
    assert by["Raise"]["message"].str.contains("a bug in a plug-in").all()
    assert (by["Hog"]["outcome"] == "error").all()
    assert by["Hog"]["message"].str.contains("MemoryError|out of memory").all()
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert len(summary["groups"]) == 5


def test_a_killed_run_resumes_with_every_trial_exactly_once(tmp_path: Path) -> None:
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "placebench", "run", "--suite", "stable-pose", "--trials", "16"]
    cmd += ["--workers", "2", "--out", str(out), "-q"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, start_new_session=True)
    rows = out / "rows"
    deadline = time.time() + 120
    while time.time() < deadline and len(list(rows.glob("*.json")) if rows.is_dir() else []) < 5:
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGKILL)  # the runner and its trial processes, mid-suite
    proc.wait()
    before = len(list(rows.glob("*.json")))
    assert 5 <= before < 16, before
    assert not (out / "summary.json").exists()
    for leftover in out.rglob(".*"):  # a temporary file may be left; a half-written row may not
        assert leftover.name.endswith(".tmp")
    result = run_suite(RunOptions("stable-pose", out, trials=16, workers=2, resume=True))
    assert result.ran == 16 - before
    table = result.table
    assert len(table) == 16
    assert not table.duplicated(["group", "trial"]).any()
    fresh = run_suite(RunOptions("stable-pose", tmp_path / "fresh", trials=16, workers=2)).table
    pd.testing.assert_frame_equal(comparable(table), comparable(fresh))


def test_resume_refuses_another_run_and_a_rerun_needs_resume(tmp_path: Path) -> None:
    run_suite(RunOptions("stable-pose", tmp_path, trials=2, workers=1))
    with pytest.raises(ConfigError, match="--resume"):
        run_suite(RunOptions("stable-pose", tmp_path, trials=2, workers=1))
    with pytest.raises(ConfigError, match=r"differs in .*master_seed"):
        run_suite(RunOptions("stable-pose", tmp_path, trials=2, workers=1, master_seed=7, resume=True))
    again = run_suite(RunOptions("stable-pose", tmp_path, trials=2, workers=1, resume=True))
    assert again.ran == 0


def test_outputs_follow_the_contract(tmp_path: Path) -> None:
    result = run_suite(RunOptions("stable-pose", tmp_path, trials=4, workers=2))
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["benchmark_version"] == BENCHMARK_VERSION == 2
    assert summary["suite"] == "stable-pose"
    metric = summary["groups"][0]["metrics"]["stable_pose"]
    # The contract's fields, and (benchmark version 2) which trials the denominator counts.
    assert set(metric) == {"successes", "trials", "rate", "ci_low", "ci_high", "target", "met", "denominator"}
    assert metric["denominator"].startswith("every trial")
    assert metric["trials"] == 4
    assert metric["target"] == 0.7
    assert "placing" not in summary["groups"][0]["metrics"]  # the suite does not exercise it
    table = pd.read_parquet(tmp_path / "trials.parquet")
    for column in ("suite", "trial", "seed", "object", "object_class", "algo_stable_pose", "outcome"):
        assert column in table
    for column in ("failure_stage", "failure_reason", "benchmark_version", "mujoco_version", "git_revision"):
        assert column in table
    assert {"support_normal_x", "support_normal_y", "support_normal_z"} <= set(table.columns)
    assert (tmp_path / "config.toml").read_text().startswith("# suite stable-pose")
    assert result.summary == summary


def test_several_names_for_a_stage_are_compared_on_the_same_trials() -> None:
    groups = algorithm_groups(["stable_pose=thesis,bbox", "site=any-reachable"])
    assert [g.stable_pose for g in groups] == ["thesis", "bbox"]
    assert (
        len(
            algorithm_groups(
                ["stable_pose=thesis", "stable_pose=bbox", "planner=rrt-connect,ompl-rrtconnect"]
            )
        )
        == 4
    )


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--suite", "nonsense"], "Unknown suite 'nonsense'. Valid choices: basic"),
        (["--suite", "basic", "--algo", "stable_pose=nonsense"], "thesis, thesis-margin"),
        (["--suite", "basic", "--algo", "nonsense=thesis"], "Unknown stage"),
        (["--suite", "basic", "--set", "nonsense=1"], "unknown key"),
        (["--suite", "basic", "--set", "clutter.levels=[-1]"], "clutter"),
        (["--suite", "basic", "--images", "some"], "Valid choices: none, failures, all"),
        (["--suite", "basic", "--executor", "cloud"], "Valid choices: local"),
        (["--suite", "basic", "--trials", "0"], "argument --trials: '0' is out of range"),
    ],
)
def test_bad_input_exits_2_before_any_trial(
    argv: list[str], words: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["run", *argv, "--out", str(out), "-q"]) == 2
    assert words in capsys.readouterr().err
    assert not (out / "rows").exists()


def test_a_malformed_suite_file_is_named(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "broken.toml").write_text("trials = [unclosed\n")
    monkeypatch.setenv("PLACEBENCH_TASKS_DIR", str(tmp_path))
    assert main(["run", "--suite", "broken", "--out", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err
    assert "broken.toml" in err
    assert "malformed TOML" in err


def test_progress_line_has_counts_and_eta() -> None:
    from placebench.runner.progress import Progress

    line = format_progress(Progress(5, 20, 4, 1, 65.0, 195.0))
    assert "5/20 trials" in line
    assert "4 successes (80%)" in line
    assert "1 errors" in line
    assert "ETA 3m15s" in line


def test_unknown_suite_is_an_invalid_choice(tmp_path: Path) -> None:
    with pytest.raises(InvalidChoiceError):
        run_suite(RunOptions("nonsense", tmp_path))


def test_images_of_chosen_trials_show_the_start_and_the_end(tmp_path: Path) -> None:
    import numpy as np
    from PIL import Image

    from placebench.runner.trial_spec import ArtifactPolicy

    result = run_suite(RunOptions("basic", tmp_path, trials=1, workers=1, images=ArtifactPolicy.ALL))
    row = result.table.iloc[0]
    start, end = Path(row["image_start"]), Path(row["image_end"])
    assert start.parent == tmp_path / "images"
    for path in (start, end):
        pixels = np.asarray(Image.open(path).convert("L"), dtype=float)
        assert pixels.std() > 5.0  # a rendered scene, not a blank frame
    assert not np.array_equal(np.asarray(Image.open(start)), np.asarray(Image.open(end)))


_REPORT_PACKAGE = """
import os, sys
import placebench
from placebench.runner.isolation import process_context, start_fork_server

def report(queue):
    queue.put((sys.modules["placebench"].__file__, "placebench.runner.trial" in sys.modules))

if __name__ == "__main__":
    start_fork_server()
    ctx = process_context()
    queue = ctx.Queue()
    child = ctx.Process(target=report, args=(queue,))
    child.start()
    print(placebench.__file__, *queue.get(), os.environ.get("PYTHONSAFEPATH"))
    child.join()
"""


def test_trial_processes_run_the_runners_package_whatever_the_working_directory(tmp_path: Path) -> None:
    # Python 3.11's fork server imports its preloads with the working directory first: run from a
    # directory holding another `placebench` (another checkout), the trials ran that code.
    (tmp_path / "placebench").mkdir()
    (tmp_path / "placebench" / "__init__.py").write_text("")  # another checkout, here empty
    script = tmp_path / "scripts" / "report.py"
    script.parent.mkdir()
    script.write_text(_REPORT_PACKAGE)
    out = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=120, check=True
    )
    parent, child, preloaded, safe_path = out.stdout.split()
    assert child == parent == str(ROOT / "placebench" / "__init__.py")
    assert preloaded == "True"  # the fork server's preloads ran (from the same package)
    assert safe_path == "None"  # the runner's own environment is as it was


def test_a_trial_process_running_another_package_gives_an_error_row_naming_both(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The runner passes its package's file to the trial's process, which refuses to run a trial
    # from another one (a fork server restarted with another path would otherwise go unnoticed).
    monkeypatch.setattr(isolation, "_package", lambda: "/elsewhere/placebench/__init__.py")
    row = isolation.run_isolated(TrialSpec(load_suite("stable-pose"), 0, 0), TrialLimits(time_limit=60.0))
    assert row["outcome"] == "error"
    assert row["failure_stage"] == "trial"
    assert "the runner from /elsewhere/placebench/__init__.py" in row["message"]
    assert str(ROOT / "placebench" / "__init__.py") in row["message"]  # the trial's own
