"""``--executor ray``: the local pool's rows, a lost worker survived, a clear message without Ray."""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pandas as pd
import pytest

from placebench.cli import main
from placebench.runner.executor import ExecutorKind
from placebench.runner.suite_runner import RunOptions, run_suite
from tests.test_runner import comparable

HAVE_RAY = importlib.util.find_spec("ray") is not None
needs_ray = pytest.mark.skipif(not HAVE_RAY, reason="Ray is not installed (pip install 'placebench[ray]')")
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def ray_session(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    import ray

    # The Ray workers inherit the environment of the instance: set what they need before it starts.
    marker = tmp_path_factory.mktemp("ray") / "attempts"
    os.environ["PYTHONPATH"] = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    os.environ["PLACEBENCH_KILL_MARKER"] = str(marker)
    ray.init(num_cpus=2, log_to_driver=False, include_dashboard=False)
    yield marker
    ray.shutdown()


@needs_ray
def test_ray_gives_the_local_trials_table(ray_session, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    local = run_suite(RunOptions("stable-pose", tmp_path / "local", trials=6, workers=2)).table
    remote = run_suite(
        RunOptions("stable-pose", tmp_path / "ray", trials=6, workers=2, executor=ExecutorKind.RAY)
    ).table
    pd.testing.assert_frame_equal(comparable(local), comparable(remote))


@needs_ray
def test_a_killed_ray_worker_is_retried_and_its_trial_appears_once(ray_session, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    marker = ray_session
    algo = "stable_pose=tests.plugins.crashing:KillRayWorkerOnce"
    result = run_suite(
        RunOptions(
            "stable-pose",
            tmp_path / "run",
            trials=1,
            workers=1,
            executor=ExecutorKind.RAY,
            algorithms=(algo,),
        )
    )
    assert marker.read_text() == "2"  # the first attempt lost its worker, the retry finished
    table = result.table
    assert len(table) == 1
    assert table.loc[0, "outcome"] in ("success", "failure")
    assert table.loc[0, "stable_pose"] in (True, False)


@needs_ray
def test_resume_works_across_executors(ray_session, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "run"
    run_suite(RunOptions("stable-pose", out, trials=3, workers=2))
    result = run_suite(
        RunOptions("stable-pose", out, trials=3, workers=2, executor=ExecutorKind.RAY, resume=True)
    )
    assert result.ran == 0
    assert len(result.table) == 3


def test_without_ray_the_message_says_how_to_install(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    assert (
        main(
            [
                "run",
                "--suite",
                "stable-pose",
                "--trials",
                "1",
                "--executor",
                "ray",
                "--out",
                str(tmp_path),
                "-q",
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "pip install 'placebench[ray]'" in err
    assert not (tmp_path / "run.json").exists()  # before any file is written
