"""The viewer's playback, the terminal's header and failure breakdown, trial logs, compare's directories."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

import mujoco
import numpy as np
import pandas as pd
import pytest

from placebench.cli.runs import compare_directory
from placebench.evaluation.failure_breakdown import failure_classes, format_breakdown, format_strikes
from placebench.replay.timeline import SETTLING, Playback, caption, stage_at, stage_spans
from placebench.replay.viewer import END, LEFT, RIGHT, SPACE, handle_key, overlay
from placebench.runner.progress import Progress, RunPlan, format_progress
from placebench.runner.suite_runner import RunOptions, run_suite
from placebench.runner.trial_log import trial_log
from placebench.sim.recording import Event, Recording, RecordingError, StateRecorder
from placebench.sim.simulation import Simulation


def _recording() -> Recording:
    """10 s at 10 Hz: three stages, a release at 7 s."""
    n = 101
    events = (
        Event(0.0, "prepare start"),
        Event(0.0, "prepare end", {"ok": True}),
        Event(0.0, "model_object start"),
        Event(4.0, "model_object end", {"ok": True, "model_points": 10}),
        Event(4.0, "place start"),
        Event(7.0, "release"),
        Event(8.0, "place end", {"ok": True}),
    )
    return Recording(
        np.linspace(0.0, 10.0, n),
        np.zeros((n, 1), np.float32),
        np.zeros((n, 0, 3), np.float32),
        np.zeros((n, 0, 4), np.float32),
        np.zeros(1),
        events,
        {
            "row": {
                "suite": "basic",
                "trial": 7,
                "object": "mug",
                "outcome": "failure",
                "failure_stage": "place",
                "failure_reason": "rolled",
            }
        },
        10.0,
    )


def test_stage_spans_and_the_stage_at_each_moment() -> None:
    spans = stage_spans(_recording())
    assert [s.stage for s in spans] == ["prepare", "model_object", "place"]
    assert stage_at(spans, 2.0) == "model_object"
    assert stage_at(spans, 5.0) == "place"
    assert stage_at(spans, 9.0) == SETTLING
    text = caption(_recording(), spans, 50)
    assert text == "basic trial 7 | mug | place | t=  5.0 s | failure at place: rolled"


def test_playback_plays_pauses_steps_and_jumps() -> None:
    p = Playback(_recording(), speed=2.0)
    assert p.playing
    assert p.frame == 0
    p.advance(1.0)  # 2 simulated seconds
    assert p.frame == 20
    handle_key(p, SPACE)
    assert not p.playing
    p.advance(1.0)
    assert p.frame == 20  # paused
    handle_key(p, RIGHT)
    handle_key(p, RIGHT)
    handle_key(p, LEFT)
    assert p.frame == 21
    handle_key(p, ord("3"))  # the third stage: place, from 4 s
    assert p.stage == "place"
    assert p.time == pytest.approx(4.0)
    assert p.jump("model_object") == "model_object"
    assert p.frame == 0
    assert p.jump(9) is None
    handle_key(p, END)
    assert p.frame == 100
    handle_key(p, ord("="))
    assert p.speed == 4.0
    p.toggle()
    p.advance(100.0)
    assert p.frame == 100
    assert not p.playing
    labels, values = overlay(p, _recording().meta["row"])
    assert "verdict" in labels
    assert "failure at place: rolled" in values


def test_a_recording_refuses_a_model_of_another_size(tmp_path: Path) -> None:
    model = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>"
    )
    sim = Simulation(model)
    recorder = StateRecorder(model, rate=50.0)
    sim.add_controller(recorder)
    recorder.mark(0.0, "drop start")
    sim.run_for(1.0)
    recording = recorder.finish(sim.data)
    assert recording.frames == 50 + 1  # 0, 0.02, ..., 0.98 (ticks before each step), and the final state
    data = mujoco.MjData(model)
    recording.apply(model, data, -1)
    assert np.allclose(data.qpos, sim.data.qpos)
    other = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='0.1'/></worldbody></mujoco>")
    with pytest.raises(RecordingError, match="not the recorded one"):
        recording.apply(other, mujoco.MjData(other), 0)
    with pytest.raises(RecordingError, match="must be > 0 Hz"):
        StateRecorder(model, rate=0.0)
    path = tmp_path / "r.npz"
    recording.save(path)
    assert Recording.load(path).events[0].label == "drop start"
    with pytest.raises(RecordingError, match="no such recording"):
        Recording.load(tmp_path / "missing.npz")


def _table() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "group": [0] * 6,
            "trial": range(6),
            "outcome": ["success", "failure", "failure", "error", "failure", "success"],
            "failure_stage": ["", "place", "place", "stable_pose", "place", ""],
            "failure_reason": ["", "rolled", "rolled", "error", "dropped", ""],
        }
    )


def test_the_failure_breakdown_counts_stage_and_reason_with_examples() -> None:
    classes = failure_classes(_table())
    assert [(c.stage, c.reason, c.count, c.trials) for c in classes] == [
        ("place", "rolled", 2, (1, 2)),
        ("place", "dropped", 1, (4,)),
        ("stable_pose", "error", 1, (3,)),
    ]
    text = format_breakdown(_table(), examples=1)
    assert "place / rolled" in text
    assert "trials 1, ..." in text
    assert format_breakdown(_table()[_table()["outcome"] == "success"]) == ""


def test_what_held_objects_struck_is_listed_beside_the_failures() -> None:
    table = _table().assign(object_struck=["shelf0", None, "", "world", "", ""])
    text = format_strikes(table, examples=1)
    assert "2 of 6 trials, 1 of them placed; trials 0 (shelf0), ..." in text
    assert "not judged" in text
    assert format_strikes(_table()) == ""  # a run made before the column
    assert format_strikes(table.assign(object_struck="")) == ""


def test_the_header_and_the_progress_line() -> None:
    plan = RunPlan("basic", 50, ("", "stable_pose=bbox"), 2, "local", "results/x", 100, "render", "failures")
    header = plan.header()
    for part in (
        "suite basic",
        "50 trials x 2 groups = 100",
        "2 workers",
        "thesis defaults | stable_pose=bbox",
        "results/x",
    ):
        assert part in header
    line = format_progress(Progress(3, 10, 2, 0, 5.0, 12.0))
    assert "3/10 trials" in line
    assert "\r" not in line


def test_two_comparisons_of_one_stage_get_their_own_directories() -> None:
    def args(algo: list[str]) -> argparse.Namespace:
        return argparse.Namespace(
            suite="basic", suite_file=None, trials=20, seed=None, algo=algo, set=[], stack=[]
        )

    a = compare_directory(args(["stable_pose=thesis,bbox"]), "stable_pose", "stable_pose=thesis,bbox")
    b = compare_directory(args(["stable_pose=thesis,oracle"]), "stable_pose", "stable_pose=thesis,oracle")
    c = compare_directory(
        args(["stable_pose=thesis,bbox", "place=thesis"]), "stable_pose", "stable_pose=thesis,bbox"
    )
    assert a.startswith("compare-basic-stable_pose-thesis-vs-bbox-")
    assert len({a, b, c}) == 3
    assert a == compare_directory(args(["stable_pose=thesis,bbox"]), "stable_pose", "stable_pose=thesis,bbox")


def test_the_trial_log_keeps_a_plugins_whole_traceback(tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = run_suite(
        RunOptions(
            "basic", out, trials=1, workers=1, algorithms=("stable_pose=tests.plugins.crashing:Raise",)
        )
    )
    row = result.table.iloc[0]
    assert row["failure_stage"] == "stable_pose"
    assert row["log"] == "logs/g000-t000000.log"
    log = (out / row["log"]).read_text()
    assert "stable_pose raised" in log
    assert "Traceback (most recent call last)" in log
    assert 'raise ValueError("a bug in a plug-in")' in log
    assert (out / "recordings" / "g000-t000000.npz").is_file()  # a failure: kept by default


def test_trial_log_writes_only_while_the_block_runs(tmp_path: Path) -> None:
    path = tmp_path / "logs" / "t.log"
    logger = logging.getLogger("placebench.test")
    with trial_log(path):
        logger.info("inside")
    logger.warning("outside")
    with pytest.raises(RuntimeError), trial_log(tmp_path / "logs" / "u.log"):
        raise RuntimeError("boom")
    assert "inside" in path.read_text()
    assert "outside" not in path.read_text()
    assert "RuntimeError: boom" in (tmp_path / "logs" / "u.log").read_text()
